// Camera mathematics for previewing drone shows: look-at and perspective matrices in the OpenGL
// convention, world-to-pixel projection, the show's bounding box and the camera presets.
//
// Frames and units (DESIGN.md section 5): the world is right-handed with z up, in metres; the
// audience stands at negative y and looks along +y; the ground is z = 0. View space is OpenGL's:
// the camera sits at the origin looking down -z with +y up and +x to the right. Clip space has
// x, y, z in [-1, 1] after the perspective divide. Pixel coordinates have x to the right and y
// down, with the origin at the top-left corner of the image, so pixel (i, j) covers
// [i, i + 1) x [j, j + 1) and has its centre at (i + 0.5, j + 0.5).
//
// Nothing here touches GL; the matrices are what a renderer uploads (column-major, as Eigen and
// GL both store them). Invalid arguments (a camera whose up vector is parallel to its viewing
// direction, a non-positive aspect ratio, an inverted box) are programmer bugs and are asserted.
#pragma once

#include <Eigen/Core>
#include <array>
#include <optional>
#include <string_view>

#include "core/common/error.h"

namespace swan::render {

// An axis-aligned box in world coordinates (metres). Valid when every component is finite and
// min <= max componentwise; min == max (a single point, or a flat or line-shaped show) is valid.
struct Bounds {
  Eigen::Vector3d min = Eigen::Vector3d::Zero();
  Eigen::Vector3d max = Eigen::Vector3d::Zero();

  // The box containing exactly one point.
  static Bounds Around(const Eigen::Vector3d& point);

  // True when all components are finite and min <= max componentwise.
  [[nodiscard]] bool IsValid() const;
  [[nodiscard]] Eigen::Vector3d Center() const;
  // Edge lengths along x, y and z (metres); zero for a degenerate axis.
  [[nodiscard]] Eigen::Vector3d Size() const;
  // Radius of the smallest sphere around Center() that contains the box (half the diagonal).
  [[nodiscard]] double Radius() const;
  // The eight corners; corner i takes max along axis k when bit k of i is set, min otherwise.
  [[nodiscard]] std::array<Eigen::Vector3d, 8> Corners() const;
  // True when `point` lies inside the box or on its boundary.
  [[nodiscard]] bool Contains(const Eigen::Vector3d& point) const;
  // Grows the box just enough to contain `point`.
  void Extend(const Eigen::Vector3d& point);
};

// A pinhole perspective camera. The defaults describe a spectator 10 m in front of the origin at
// eye height 1.7 m, looking along +y.
struct Camera {
  Eigen::Vector3d eye = Eigen::Vector3d(0.0, -10.0, 1.7);   // Position (metres, world).
  Eigen::Vector3d target = Eigen::Vector3d(0.0, 0.0, 1.7);  // Point looked at (world).
  Eigen::Vector3d up = Eigen::Vector3d::UnitZ();            // Approximate up; need not be unit.
  double vertical_fov_deg = 45.0;  // Full vertical field of view, in (0, 180) degrees.
  double near_m = 0.1;             // Distance of the near clip plane, > 0.
  double far_m = 1000.0;           // Distance of the far clip plane, > near_m.

  // World-to-view transform (gluLookAt): maps `eye` to the origin and `target` onto the -z axis,
  // with `up` projected into the image's +y. Requires eye != target and `up` not parallel to
  // target - eye (asserted).
  [[nodiscard]] Eigen::Matrix4f ViewMatrix() const;

  // View-to-clip transform (gluPerspective) for an image of width / height = `aspect` (> 0):
  // depth near_m maps to clip z = -1 and far_m to +1.
  [[nodiscard]] Eigen::Matrix4f ProjectionMatrix(double aspect) const;
};

// Projects a world point into a `width` x `height` pixel image (both > 0, aspect = width / height)
// seen by `camera`, in double precision but with exactly the transform of ViewMatrix() and
// ProjectionMatrix(). Returns std::nullopt when the point is at or behind the eye plane (no
// meaningful image position). Points in front of the camera are projected even when they fall
// outside the image or outside [near_m, far_m]; the caller checks the range it needs.
[[nodiscard]] std::optional<Eigen::Vector2d> ProjectToPixel(const Camera& camera,
                                                            const Eigen::Vector3d& world, int width,
                                                            int height);

enum class CameraPreset {
  kAudience,  // A spectator on the ground at negative y, eye height 1.7 m, looking along +y.
  kTop,       // Straight down (-z) from above the show; image right = +x, image up = +y.
  kOrbit,     // Circling the show's centre at an elevation of 20 degrees.
};

inline constexpr std::array<CameraPreset, 3> kAllCameraPresets = {
    CameraPreset::kAudience, CameraPreset::kTop, CameraPreset::kOrbit};

// The preset's stable lower-case name: "audience", "top" or "orbit".
[[nodiscard]] std::string_view CameraPresetName(CameraPreset preset);

// Parses a name produced by CameraPresetName (exact, lower case). An unknown name yields an
// ErrorCode::kInvalidArgument error that quotes it and lists the valid names
// "audience, top, orbit".
[[nodiscard]] Expected<CameraPreset> ParseCameraPreset(std::string_view name);

// A camera that shows all of `show_bounds` (a valid box, asserted) in an image of width / height
// = `aspect` (> 0), with a margin: the camera looks at the box centre from far enough away that
// the box's bounding sphere, enlarged by 10 %, fits within both the vertical and the horizontal
// field of view. Boxes smaller than 1 m across (down to a single point) are framed as if they were
// 1 m across. The clip planes enclose the box with room to spare. `orbit_angle_rad` is used only
// by kOrbit: 0 puts the camera on the audience side (negative y of the centre) and positive
// angles move it counter-clockwise seen from above (towards +x first).
[[nodiscard]] Camera PresetCamera(CameraPreset preset, const Bounds& show_bounds, double aspect,
                                  double orbit_angle_rad = 0.0);

}  // namespace swan::render
