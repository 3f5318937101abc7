// The bird subject: a gull (1.3 m wingspan) circling on a 2.6 m radius at 5 m/s, banked into the
// turn, flapping at 3.5 Hz: at 16 frames/s a wing beat spans under five frames, so the thin
// wings move many pixels between frames and fold back on the upstroke.
#include <algorithm>
#include <cmath>

#include "core/studio/studio_subjects.h"

namespace swan::studio::internal {
namespace {

constexpr double kFlapHz = 3.5;
constexpr double kSpeedMps = 5.0;
constexpr double kCircleRadiusM = 2.6;
constexpr double kAltitudeM = 3.2;
constexpr double kBankRad = 35.0 * M_PI / 180.0;

class Bird final : public SubjectModel {
 public:
  explicit Bird(SubjectContext& context) : params_(context.params) {
    const Eigen::Vector3f mantle = PickColor(context.colors, 0, {0.58F, 0.61F, 0.66F});
    const Eigen::Vector3f tips = PickColor(context.colors, 1, {0.06F, 0.06F, 0.07F});
    const Eigen::Vector3f white(0.94F, 0.94F, 0.93F);
    const std::uint64_t seed = context.rng.NextU64();
    TextureSink& sink = context.textures;
    const int body_texture = BodyTexture(sink, mantle, white, seed);
    const int wing_texture = WingTexture(sink, mantle, tips, white, seed ^ 0x9);
    const int beak_texture = sink.Add(PaintTexture(32, 32, [](double, double v) {
      return Eigen::Vector3f(Mix({0.95F, 0.78F, 0.15F}, {0.85F, 0.2F, 0.1F}, Step(0.6, 0.7, v)));
    }));
    const int head_texture = HeadTexture(sink, white, seed ^ 0x5);

    body_ = Add("body", body_texture, 32,
                {{0.0, 0.035, 0.03}, {0.12, 0.07, 0.072}, {0.26, 0.068, 0.07}, {0.38, 0.045, 0.05}},
                0.06, 0.05);
    head_ = Add("head", head_texture, 24, {{0.0, 0.042, 0.044}, {0.06, 0.04, 0.042}}, 0.035, 0.04);
    beak_ = Add("beak", beak_texture, 12, {{0.0, 0.012, 0.016}, {0.05, 0.004, 0.006}}, 0.01, 0.006);
    tail_ = Add("tail", wing_texture, 16, {{0.0, 0.04, 0.012}, {0.14, 0.075, 0.006}}, 0.02, 0.02);
    wings_[0] =
        Add("left_wing", wing_texture, 24,
            {{0.0, 0.1, 0.02}, {0.26, 0.095, 0.016}, {0.45, 0.075, 0.01}, {0.62, 0.03, 0.004}},
            0.03, 0.04);
    wings_[1] =
        Add("right_wing", wing_texture, 24,
            {{0.0, 0.1, 0.02}, {0.26, 0.095, 0.016}, {0.45, 0.075, 0.01}, {0.62, 0.03, 0.004}},
            0.03, 0.04);
  }

  std::vector<SurfaceMesh> Pose(int frame) const override {
    const double t = frame / params_.fps * params_.motion_speed;
    // Circling counter-clockwise seen from above, centred behind the origin.
    const double omega = kSpeedMps / kCircleRadiusM;
    const double angle = omega * t - 0.5 * M_PI;
    const Eigen::Vector3d center(0.0, kCircleRadiusM * 0.6, kAltitudeM);
    const double flap = 2.0 * M_PI * kFlapHz * t;
    const Eigen::Vector3d position =
        center + Eigen::Vector3d(kCircleRadiusM * std::cos(angle),
                                 0.6 * kCircleRadiusM * std::sin(angle),
                                 0.35 * std::sin(0.7 * t) - 0.03 * std::sin(flap));
    const double heading = std::atan2(0.6 * std::cos(angle), -std::sin(angle));
    const Eigen::Matrix3d rotation =
        (Eigen::AngleAxisd(heading, Eigen::Vector3d::UnitZ()) *
         Eigen::AngleAxisd(-kBankRad, Eigen::Vector3d::UnitX()) *
         Eigen::AngleAxisd(-0.05 * std::cos(flap), Eigen::Vector3d::UnitY()))
            .toRotationMatrix();
    const auto world = [&](const Eigen::Vector3d& local) {
      return Eigen::Vector3d(position + rotation * local);
    };
    const Eigen::Vector3d forward = rotation * Eigen::Vector3d::UnitX();
    const Eigen::Vector3d left = rotation * Eigen::Vector3d::UnitY();
    const Eigen::Vector3d up = rotation * Eigen::Vector3d::UnitZ();

    std::vector<SurfaceMesh> meshes(Parts().size());
    auto emit = [&](int part, const std::vector<Eigen::Vector3d>& points,
                    const Eigen::Vector3d& side, const Eigen::Vector3d& fallback) {
      const Shape& shape = shapes_[static_cast<std::size_t>(part - 1)];
      std::vector<double> lengths;
      double total = 0.0;
      for (std::size_t i = 0; i + 1 < points.size(); ++i) {
        lengths.push_back((points[i + 1] - points[i]).norm());
        total += lengths.back();
      }
      std::vector<ProfileRing> control = shape.control;
      const double scale = total / std::max(control.back().s, 1e-9);
      for (auto& ring : control) ring.s *= scale;
      const auto profile = CappedProfile(control, 12, shape.cap_start, shape.cap_end, 4);
      meshes[static_cast<std::size_t>(part - 1)] =
          TubeMesh(BentTube(profile, ChainThrough(points, side, fallback), lengths), shape.segments,
                   1.0, part, shape.texture);
    };
    // Body from the vent to the neck; ring x = left, y = z x x = up: u = 0.25 is the back.
    emit(body_, {world({-0.2, 0.0, 0.0}), world({0.0, 0.0, 0.01}), world({0.18, 0.0, 0.02})}, left,
         up);
    emit(head_, {world({0.2, 0.0, 0.045}), world({0.26, 0.0, 0.05})}, left, up);
    emit(beak_, {world({0.295, 0.0, 0.045}), world({0.345, 0.0, 0.035})}, left, up);
    const double tail_spread = 0.02 * std::sin(flap);
    emit(tail_, {world({-0.2, 0.0, 0.0}), world({-0.34, 0.0, 0.01 + tail_spread})}, left, up);

    // Wings: shoulder -> wrist -> tip. The downstroke is extended; on the upstroke the wrist
    // bends and the hand sweeps back.
    const double shoulder = 0.2 + 0.7 * std::sin(flap);
    const double wrist = 0.35 * std::sin(flap - 0.9);
    const double fold = 0.45 * std::max(0.0, -std::cos(flap - 0.4));
    for (int side = 0; side < 2; ++side) {
      const double s = side == 0 ? 1.0 : -1.0;
      const Eigen::Vector3d root(0.06, 0.05 * s, 0.035);
      // Inner wing: raised by `shoulder` about the body axis.
      const Eigen::Vector3d inner(0.02 - 0.06 * fold, s * std::cos(shoulder), std::sin(shoulder));
      const Eigen::Vector3d elbow = root + 0.27 * inner.normalized();
      const double outer_angle = shoulder + wrist;
      const Eigen::Vector3d outer(-0.25 - 0.6 * fold, s * std::cos(outer_angle),
                                  std::sin(outer_angle));
      const Eigen::Vector3d tip = elbow + 0.36 * outer.normalized();
      emit(wings_[side], {world(root), world(elbow), world(tip)}, forward, up);
    }
    return meshes;
  }

  CameraStyle Camera() const override {
    CameraStyle style;
    style.azimuth_deg = 0.0;
    style.elevation_deg = -6.0;
    // Followed at a distance where the outstretched wings nearly fill the picture, so its wing
    // beats stay large and the circling shows it from every side.
    style.fill = 0.8;
    style.min_eye_height_m = 1.5;
    style.tracking = true;
    return style;
  }
  Habitat Home() const override { return Habitat::kAir; }

 private:
  struct Shape {
    int texture = -1;
    int segments = 16;
    std::vector<ProfileRing> control;
    double cap_start = 0.0;
    double cap_end = 0.0;
  };

  int Add(const std::string& name, int texture, int segments, std::vector<ProfileRing> control,
          double cap_start, double cap_end) {
    shapes_.push_back(Shape{texture, segments, std::move(control), cap_start, cap_end});
    return AddPart(name);
  }

  static int BodyTexture(TextureSink& sink, const Eigen::Vector3f& mantle,
                         const Eigen::Vector3f& white, std::uint64_t seed) {
    const ValueNoise noise(seed, 16, 16);
    return sink.Add(PaintTexture(256, 256, [=](double u, double v) {
      const double back = 1.0 - Step(0.12, 0.18, std::abs(u - 0.25));
      const Eigen::Vector3f c = Mix(white, mantle, back * Step(0.2, 0.3, v));
      return Eigen::Vector3f(c * static_cast<float>(0.85 + 0.3 * noise.Fbm(u * 16, v * 16, 4)));
    }));
  }
  static int HeadTexture(TextureSink& sink, const Eigen::Vector3f& white, std::uint64_t seed) {
    const ValueNoise noise(seed, 8, 8);
    return sink.Add(PaintTexture(128, 128, [=](double u, double v) {
      // Ring x is the bird's left: the eyes sit at u = 0 and u = 0.5, near the front.
      const double eye = std::max(1.0 - Step(0.03, 0.045, std::hypot(u - 0.0, v - 0.62)),
                                  std::max(1.0 - Step(0.03, 0.045, std::hypot(u - 1.0, v - 0.62)),
                                           1.0 - Step(0.03, 0.045, std::hypot(u - 0.5, v - 0.62))));
      const Eigen::Vector3f c = white * static_cast<float>(0.9 + 0.15 * noise.Fbm(u * 8, v * 8, 3));
      return Eigen::Vector3f(Mix(c, {0.05F, 0.05F, 0.05F}, eye));
    }));
  }
  static int WingTexture(TextureSink& sink, const Eigen::Vector3f& mantle,
                         const Eigen::Vector3f& tips, const Eigen::Vector3f& white,
                         std::uint64_t seed) {
    const ValueNoise noise(seed, 16, 32);
    return sink.Add(PaintTexture(256, 256, [=](double u, double v) {
      // Ring x points forward (the leading edge at u = 0), v runs from the shoulder to the tip.
      const double trailing = 1.0 - Step(0.08, 0.14, std::abs(u - 0.5));
      const double feathers =
          0.5 + 0.5 * std::cos(2.0 * M_PI * 28.0 * v + 4.0 * noise.At(u * 4, v * 8));
      Eigen::Vector3f c = mantle * static_cast<float>(0.85 + 0.3 * noise.Fbm(u * 16, v * 32, 3));
      c = Mix(c, c * 0.75F, Step(0.7, 0.95, feathers) * Step(0.3, 0.5, v));
      c = Mix(c, white, 0.8 * trailing * (1.0 - Step(0.6, 0.7, v)));
      const double tip = Step(0.72, 0.78, v);
      Eigen::Vector3f dark = tips * static_cast<float>(0.8 + 0.4 * noise.Fbm(u * 16, v * 32, 2));
      // The white "mirror" spots near the tips of a gull's primaries.
      const double mirror = 1.0 - Step(0.03, 0.05, std::hypot((u - 0.5) * 0.6, v - 0.9));
      dark = Mix(dark, white, mirror);
      return Eigen::Vector3f(Mix(c, dark, tip));
    }));
  }

  const StudioParams& params_;
  std::vector<Shape> shapes_;
  int body_ = 0;
  int head_ = 0;
  int beak_ = 0;
  int tail_ = 0;
  int wings_[2] = {0, 0};
};

}  // namespace

std::unique_ptr<SubjectModel> MakeBird(SubjectContext& context) {
  return std::make_unique<Bird>(context);
}

}  // namespace swan::studio::internal
