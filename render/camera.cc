#include "render/camera.h"

#include <Eigen/Geometry>
#include <algorithm>
#include <cassert>
#include <cmath>
#include <cstddef>
#include <numbers>
#include <string>
#include <utility>

namespace swan::render {
namespace {

// Preset framing. 45 degrees is a typical "normal lens" vertical field of view; the 10 % margin
// keeps the outermost drones' glow sprites off the image border.
constexpr double kPresetVerticalFovDeg = 45.0;
constexpr double kFitMargin = 1.1;
// Below this radius a box is framed as if it had it, so a single point (or an empty show collapsed
// to one pad) still yields a camera at a finite, positive distance.
constexpr double kMinFitRadiusM = 0.5;
// Standing eye height of a spectator above the ground plane z = 0.
constexpr double kAudienceEyeHeightM = 1.7;
constexpr double kOrbitElevationDeg = 20.0;
// The near plane sits halfway between the eye and the box's bounding sphere and the far plane at
// twice the distance to its far side: everything in the box is inside the depth range, and the
// far/near ratio stays under 10 (the fit distance is at least 2.8 radii), which keeps depth
// precise. With kMinFitRadiusM the near plane is never closer than 0.45 m.
constexpr double kNearFraction = 0.5;
constexpr double kFarFactor = 2.0;
// Relative size below which forward x up counts as parallel (the look-at basis is undefined).
constexpr double kParallelTolerance = 1e-12;

constexpr std::array<std::pair<CameraPreset, std::string_view>, 3> kPresetNames = {{
    {CameraPreset::kAudience, "audience"},
    {CameraPreset::kTop, "top"},
    {CameraPreset::kOrbit, "orbit"},
}};

double DegToRad(double degrees) { return degrees * std::numbers::pi / 180.0; }

// gluLookAt in double precision: rows are the camera's right, up and backward axes in world
// coordinates, so that the camera looks down view-space -z.
Eigen::Matrix4d LookAt(const Eigen::Vector3d& eye, const Eigen::Vector3d& target,
                       const Eigen::Vector3d& up) {
  const Eigen::Vector3d to_target = target - eye;
  assert(to_target.norm() > 0.0 && "camera eye and target coincide");
  const Eigen::Vector3d forward = to_target.normalized();
  const Eigen::Vector3d side_unnormalized = forward.cross(up);
  assert(side_unnormalized.norm() > kParallelTolerance * up.norm() &&
         "camera up vector is parallel to its viewing direction");
  const Eigen::Vector3d side = side_unnormalized.normalized();
  const Eigen::Vector3d true_up = side.cross(forward);

  Eigen::Matrix4d view = Eigen::Matrix4d::Identity();
  view.block<1, 3>(0, 0) = side.transpose();
  view.block<1, 3>(1, 0) = true_up.transpose();
  view.block<1, 3>(2, 0) = -forward.transpose();
  view(0, 3) = -side.dot(eye);
  view(1, 3) = -true_up.dot(eye);
  view(2, 3) = forward.dot(eye);
  return view;
}

// gluPerspective in double precision.
Eigen::Matrix4d Perspective(double vertical_fov_deg, double aspect, double near_m, double far_m) {
  assert(vertical_fov_deg > 0.0 && vertical_fov_deg < 180.0);
  assert(aspect > 0.0);
  assert(near_m > 0.0 && far_m > near_m);
  const double focal = 1.0 / std::tan(DegToRad(vertical_fov_deg) / 2.0);
  Eigen::Matrix4d projection = Eigen::Matrix4d::Zero();
  projection(0, 0) = focal / aspect;
  projection(1, 1) = focal;
  projection(2, 2) = (far_m + near_m) / (near_m - far_m);
  projection(2, 3) = 2.0 * far_m * near_m / (near_m - far_m);
  projection(3, 2) = -1.0;
  return projection;
}

// Distance from the box centre at which a sphere of radius `radius_m` fits inside the viewing
// frustum. The frustum contains the cone around its axis whose half-angle is the smaller of the
// vertical and horizontal half-fields of view; a sphere at distance d subtends asin(r / d).
double FitDistance(double radius_m, double vertical_fov_deg, double aspect) {
  const double half_vertical = DegToRad(vertical_fov_deg) / 2.0;
  const double half_horizontal = std::atan(aspect * std::tan(half_vertical));
  const double half_angle = std::min(half_vertical, half_horizontal);
  return kFitMargin * radius_m / std::sin(half_angle);
}

}  // namespace

Bounds Bounds::Around(const Eigen::Vector3d& point) { return Bounds{point, point}; }

bool Bounds::IsValid() const {
  return min.allFinite() && max.allFinite() && (min.array() <= max.array()).all();
}

Eigen::Vector3d Bounds::Center() const { return 0.5 * (min + max); }

Eigen::Vector3d Bounds::Size() const { return max - min; }

double Bounds::Radius() const { return 0.5 * Size().norm(); }

std::array<Eigen::Vector3d, 8> Bounds::Corners() const {
  std::array<Eigen::Vector3d, 8> corners;
  for (int i = 0; i < 8; ++i) {
    corners[static_cast<std::size_t>(i)] =
        Eigen::Vector3d((i & 1) != 0 ? max.x() : min.x(), (i & 2) != 0 ? max.y() : min.y(),
                        (i & 4) != 0 ? max.z() : min.z());
  }
  return corners;
}

bool Bounds::Contains(const Eigen::Vector3d& point) const {
  return (point.array() >= min.array()).all() && (point.array() <= max.array()).all();
}

void Bounds::Extend(const Eigen::Vector3d& point) {
  min = min.cwiseMin(point);
  max = max.cwiseMax(point);
}

Eigen::Matrix4f Camera::ViewMatrix() const { return LookAt(eye, target, up).cast<float>(); }

Eigen::Matrix4f Camera::ProjectionMatrix(double aspect) const {
  return Perspective(vertical_fov_deg, aspect, near_m, far_m).cast<float>();
}

std::optional<Eigen::Vector2d> ProjectToPixel(const Camera& camera, const Eigen::Vector3d& world,
                                              int width, int height) {
  assert(width > 0 && height > 0);
  const double aspect = static_cast<double>(width) / static_cast<double>(height);
  const Eigen::Vector4d view = LookAt(camera.eye, camera.target, camera.up) * world.homogeneous();
  // View-space z is minus the depth along the viewing direction.
  if (view.z() >= 0.0) return std::nullopt;
  const Eigen::Vector4d clip =
      Perspective(camera.vertical_fov_deg, aspect, camera.near_m, camera.far_m) * view;
  const Eigen::Vector2d ndc = clip.head<2>() / clip.w();
  // The GL viewport maps NDC -1..1 onto the image edges 0..width and, flipped because image y
  // points down, 0..height; a pixel's centre is then at integer + 0.5 automatically.
  return Eigen::Vector2d((ndc.x() + 1.0) * 0.5 * width, (1.0 - ndc.y()) * 0.5 * height);
}

std::string_view CameraPresetName(CameraPreset preset) {
  for (const auto& [value, name] : kPresetNames) {
    if (value == preset) return name;
  }
  assert(false && "CameraPreset missing from kPresetNames");
  return {};
}

Expected<CameraPreset> ParseCameraPreset(std::string_view name) {
  for (const auto& [value, preset_name] : kPresetNames) {
    if (preset_name == name) return value;
  }
  std::string valid;
  for (const auto& entry : kPresetNames) {
    if (!valid.empty()) valid += ", ";
    valid += entry.second;
  }
  return MakeError(ErrorCode::kInvalidArgument, "unknown camera preset \"" + std::string(name) +
                                                    "\"; valid presets are: " + valid);
}

Camera PresetCamera(CameraPreset preset, const Bounds& show_bounds, double aspect,
                    double orbit_angle_rad) {
  assert(show_bounds.IsValid());
  assert(aspect > 0.0);
  const Eigen::Vector3d center = show_bounds.Center();
  const double radius_m = std::max(show_bounds.Radius(), kMinFitRadiusM);
  const double fit_distance_m = FitDistance(radius_m, kPresetVerticalFovDeg, aspect);

  Camera camera;
  camera.target = center;
  camera.vertical_fov_deg = kPresetVerticalFovDeg;
  switch (preset) {
    case CameraPreset::kAudience:
      // Standing at eye height, directly in front of the centre. The horizontal distance alone is
      // the fit distance, so the true distance is at least that even when the show floats far
      // above the spectator's eyes (the camera then tilts up towards the centre).
      camera.eye = Eigen::Vector3d(center.x(), center.y() - fit_distance_m, kAudienceEyeHeightM);
      camera.up = Eigen::Vector3d::UnitZ();
      break;
    case CameraPreset::kTop:
      camera.eye = center + fit_distance_m * Eigen::Vector3d::UnitZ();
      camera.up = Eigen::Vector3d::UnitY();
      break;
    case CameraPreset::kOrbit: {
      const double elevation = DegToRad(kOrbitElevationDeg);
      const Eigen::Vector3d direction(std::cos(elevation) * std::sin(orbit_angle_rad),
                                      -std::cos(elevation) * std::cos(orbit_angle_rad),
                                      std::sin(elevation));
      camera.eye = center + fit_distance_m * direction;
      camera.up = Eigen::Vector3d::UnitZ();
      break;
    }
  }

  const double eye_distance_m = (camera.eye - center).norm();
  camera.near_m = kNearFraction * (eye_distance_m - radius_m);
  camera.far_m = kFarFactor * (eye_distance_m + radius_m);
  return camera;
}

}  // namespace swan::render
