// The horse subject: a procedural quadruped in a transverse gallop, running along +x.
//
// Gait (after the classic descriptions of the gallop, e.g. Muybridge's plates): a four-beat
// footfall left hind, right hind, left fore, right fore, then a moment of suspension; each hoof
// is planted for a duty factor of about 0.3 of the stride and stays fixed on the ground while
// planted. Legs are solved with two-bone inverse kinematics towards the fetlock, with the fore
// knee bending forward and the hind hock backward, so the near and far legs swing past and
// occlude each other in a side view.
#include <algorithm>
#include <array>
#include <cmath>

#include "core/studio/studio_subjects.h"

namespace swan::studio::internal {
namespace {

constexpr double kSpeedMps = 6.0;
constexpr double kStrideHz = 2.1;
constexpr double kDuty = 0.26;
constexpr double kBodyHeightM = 1.22;
constexpr double kHoofLengthM = 0.17;
constexpr double kHoofCapM = 0.04;

struct LegSpec {
  const char* name;
  bool fore;
  double side;   // +1 left (+y), -1 right
  double phase;  // footfall phase within the stride
};

constexpr std::array<LegSpec, 4> kLegs = {{{"left_hind", false, 1.0, 0.0},
                                           {"right_hind", false, -1.0, 0.11},
                                           {"left_fore", true, 1.0, 0.42},
                                           {"right_fore", true, -1.0, 0.53}}};

double Smooth(double x) {
  x = std::clamp(x, 0.0, 1.0);
  return x * x * (3.0 - 2.0 * x);
}

double Lerp(double a, double b, double t) { return a + (b - a) * t; }

class Horse final : public SubjectModel {
 public:
  explicit Horse(SubjectContext& context) : params_(context.params) {
    const Eigen::Vector3f coat = PickColor(context.colors, 0, {0.46F, 0.26F, 0.13F});
    const Eigen::Vector3f mane = PickColor(context.colors, 1, {0.07F, 0.05F, 0.04F});
    const std::uint64_t seed = context.rng.NextU64();
    TextureSink& sink = context.textures;

    const int coat_texture = CoatTexture(sink, coat, seed);
    const int neck_texture = NeckTexture(sink, coat, mane, seed ^ 0x1);
    const int head_texture = HeadTexture(sink, coat, seed ^ 0x2);
    const int hair_texture = HairTexture(sink, mane, seed ^ 0x3);
    const int leg_texture = CoatTexture(sink, coat, seed ^ 0x4);
    const int sock_texture = CoatTexture(sink, mane * 1.4F, seed ^ 0x5);
    const int hoof_texture = CoatTexture(sink, {0.12F, 0.11F, 0.1F}, seed ^ 0x6);

    // Rump to chest: a round croup, a flank tucked up towards the stifle, a deep girth behind
    // the elbows and a narrower chest.
    body_ = Add("body", coat_texture, 48, 0.95,
                {{0.0, 0.24, 0.31},
                 {0.3, 0.27, 0.33},
                 {0.65, 0.28, 0.34},
                 {1.05, 0.28, 0.39},
                 {1.4, 0.25, 0.38},
                 {1.62, 0.2, 0.32}},
                0.2, 0.18);
    neck_ = Add("neck", neck_texture, 32, 1.0,
                {{0.0, 0.15, 0.27}, {0.35, 0.12, 0.18}, {0.7, 0.1, 0.13}}, 0.08, 0.06);
    head_ = Add("head", head_texture, 32, 0.9,
                {{0.0, 0.1, 0.13}, {0.22, 0.095, 0.12}, {0.5, 0.07, 0.085}, {0.58, 0.068, 0.08}},
                0.07, 0.06);
    ears_[0] = Add("left_ear", hair_texture, 12, 1.0, {{0.0, 0.03, 0.022}, {0.12, 0.012, 0.01}},
                   0.02, 0.02);
    ears_[1] = Add("right_ear", hair_texture, 12, 1.0, {{0.0, 0.03, 0.022}, {0.12, 0.012, 0.01}},
                   0.02, 0.02);
    mane_ = Add("mane", hair_texture, 16, 1.0,
                {{0.0, 0.025, 0.07}, {0.4, 0.025, 0.09}, {0.75, 0.02, 0.05}}, 0.04, 0.04);
    tail_ = Add("tail", hair_texture, 20, 1.0,
                {{0.0, 0.05, 0.05}, {0.2, 0.08, 0.09}, {0.6, 0.07, 0.08}, {0.85, 0.03, 0.04}}, 0.04,
                0.06);
    for (std::size_t l = 0; l < kLegs.size(); ++l) {
      const std::string n = kLegs[l].name;
      const bool fore = kLegs[l].fore;
      LegParts& leg = legs_[l];
      leg.upper = Add(n + "_upper", coat_texture, 24, 1.0,
                      fore ? std::vector<ProfileRing>{{0.0, 0.12, 0.15}, {0.35, 0.09, 0.1}}
                           : std::vector<ProfileRing>{{0.0, 0.15, 0.2}, {0.45, 0.1, 0.12}},
                      0.08, 0.06);
      leg.middle = Add(n + (fore ? "_forearm" : "_gaskin"), leg_texture, 20, 1.0,
                       fore ? std::vector<ProfileRing>{{0.0, 0.075, 0.085}, {0.46, 0.045, 0.05}}
                            : std::vector<ProfileRing>{{0.0, 0.08, 0.1}, {0.48, 0.045, 0.055}},
                       0.05, 0.045);
      leg.lower = Add(n + "_cannon", sock_texture, 16, 1.0,
                      {{0.0, 0.04, 0.045}, {fore ? 0.42 : 0.44, 0.033, 0.038}}, 0.04, 0.04);
      leg.hoof = Add(n + "_hoof", hoof_texture, 16, 0.8,
                     {{0.0, 0.034, 0.036},
                      {kHoofLengthM - 0.09, 0.04, 0.042},
                      {kHoofLengthM - kHoofCapM, 0.05, 0.055}},
                     0.03, kHoofCapM);
    }
  }

  std::vector<SurfaceMesh> Pose(int frame) const override {
    const double t = frame / params_.fps * params_.motion_speed;
    const double cycle = kStrideHz * t;
    const double stride_phase = cycle - std::floor(cycle);
    // Body: forward motion, a bounce and a rocking pitch, once per stride.
    const double pitch = 0.06 * std::sin(2.0 * M_PI * (stride_phase - 0.2));
    const double bounce = 0.05 * std::cos(2.0 * M_PI * (stride_phase - 0.75));
    const Eigen::Vector3d origin(kSpeedMps * t, 0.0, kBodyHeightM + bounce);
    const Eigen::Matrix3d rotation =
        Eigen::AngleAxisd(pitch, Eigen::Vector3d::UnitY()).toRotationMatrix();
    const auto world = [&](const Eigen::Vector3d& body) {
      return Eigen::Vector3d(origin + rotation * body);
    };
    const Eigen::Vector3d left = rotation * Eigen::Vector3d::UnitY();
    const Eigen::Vector3d ahead = rotation * Eigen::Vector3d::UnitX();

    std::vector<SurfaceMesh> meshes(Parts().size());
    auto emit = [&](int part, const std::vector<Eigen::Vector3d>& points,
                    const Eigen::Vector3d& side, const Eigen::Vector3d& fallback) {
      const Shape& shape = shapes_[static_cast<std::size_t>(part - 1)];
      const BoneChain chain = ChainThrough(points, side, fallback);
      std::vector<double> lengths;
      double total = 0.0;
      for (std::size_t i = 0; i + 1 < points.size(); ++i) {
        lengths.push_back((points[i + 1] - points[i]).norm());
        total += lengths.back();
      }
      // The shape's profile is given over its own length; stretch it onto the chain.
      std::vector<ProfileRing> control = shape.control;
      const double scale = total / std::max(control.back().s, 1e-9);
      for (auto& ring : control) ring.s *= scale;
      const auto profile = CappedProfile(control, 12, shape.cap_start, shape.cap_end, 5);
      meshes[static_cast<std::size_t>(part - 1)] = TubeMesh(
          BentTube(profile, chain, lengths), shape.segments, shape.exponent, part, shape.texture);
    };

    // Body from the rump to the chest, slightly arched.
    emit(body_,
         {world({-0.82, 0.0, 0.06}), world({-0.3, 0.0, 0.0}), world({0.3, 0.0, -0.03}),
          world({0.8, 0.0, 0.05})},
         left, Eigen::Vector3d::UnitZ());
    // Neck and head pump with the stride.
    const double nod = 0.12 * std::sin(2.0 * M_PI * (stride_phase - 0.1));
    const Eigen::Matrix3d neck_turn =
        Eigen::AngleAxisd(nod, Eigen::Vector3d::UnitY()).toRotationMatrix();
    const Eigen::Vector3d neck_base(0.62, 0.0, 0.16);
    const auto neck_point = [&](const Eigen::Vector3d& p) {
      return world(neck_base + neck_turn * (p - neck_base));
    };
    const Eigen::Vector3d poll(1.08, 0.0, 0.82);
    emit(neck_, {neck_point(neck_base), neck_point({0.86, 0.0, 0.5}), neck_point(poll)}, left,
         Eigen::Vector3d::UnitZ());
    const Eigen::Vector3d muzzle = poll + Eigen::Vector3d(0.42, 0.0, -0.44);
    emit(head_, {neck_point(poll), neck_point(muzzle)}, left, Eigen::Vector3d::UnitZ());
    for (int e = 0; e < 2; ++e) {
      const double s = e == 0 ? 1.0 : -1.0;
      const Eigen::Vector3d root = poll + Eigen::Vector3d(-0.02, 0.06 * s, 0.07);
      emit(ears_[e], {neck_point(root), neck_point(root + Eigen::Vector3d(0.02, 0.03 * s, 0.13))},
           left, Eigen::Vector3d::UnitX());
    }
    // The mane rides on the crest of the neck.
    emit(
        mane_,
        {neck_point({0.5, 0.0, 0.4}), neck_point({0.74, 0.0, 0.68}), neck_point({0.98, 0.0, 0.92})},
        left, Eigen::Vector3d::UnitZ());
    // The tail streams back and swings.
    const double swing = 0.25 * std::sin(2.0 * M_PI * (stride_phase + 0.3));
    const double lift = 0.15 * std::cos(2.0 * M_PI * stride_phase);
    emit(tail_,
         {world({-0.92, 0.0, 0.2}), world({-1.15, 0.1 * swing, 0.1 + 0.1 * lift}),
          world({-1.35, 0.3 * swing, -0.15 + 0.2 * lift}),
          world({-1.5, 0.45 * swing, -0.42 + 0.25 * lift})},
         left, Eigen::Vector3d::UnitZ());

    for (std::size_t l = 0; l < kLegs.size(); ++l) {
      PoseLeg(kLegs[l], legs_[l], t, origin, rotation, emit, left, ahead);
    }
    return meshes;
  }

  CameraStyle Camera() const override {
    CameraStyle style;
    style.azimuth_deg = -22.0;
    style.elevation_deg = 4.0;
    style.fill = 0.78;
    style.min_eye_height_m = 0.8;
    style.tracking = true;
    return style;
  }
  Habitat Home() const override { return Habitat::kLand; }

 private:
  struct Shape {
    int texture = -1;
    int segments = 16;
    double exponent = 1.0;
    std::vector<ProfileRing> control;
    double cap_start = 0.0;
    double cap_end = 0.0;
  };
  struct LegParts {
    int upper = 0;
    int middle = 0;
    int lower = 0;
    int hoof = 0;
  };

  int Add(const std::string& name, int texture, int segments, double exponent,
          std::vector<ProfileRing> control, double cap_start, double cap_end) {
    shapes_.push_back(Shape{texture, segments, exponent, std::move(control), cap_start, cap_end});
    return AddPart(name);
  }

  template <typename Emit>
  void PoseLeg(const LegSpec& spec, const LegParts& parts, double t, const Eigen::Vector3d& origin,
               const Eigen::Matrix3d& rotation, Emit& emit, const Eigen::Vector3d& left,
               const Eigen::Vector3d& ahead) const {
    const double lateral = 0.17 * spec.side;
    // Pivots in the body frame: the elbow (fore) and the stifle (hind); the upper part reaches
    // from the shoulder or the hip down to it.
    const Eigen::Vector3d top =
        spec.fore ? Eigen::Vector3d(0.62, lateral, 0.12) : Eigen::Vector3d(-0.68, lateral, 0.16);
    const Eigen::Vector3d pivot =
        spec.fore ? Eigen::Vector3d(0.56, lateral, -0.2) : Eigen::Vector3d(-0.5, lateral, -0.22);
    const double l1 = spec.fore ? 0.48 : 0.5;
    const double l2 = spec.fore ? 0.46 : 0.46;
    const double stride = kSpeedMps / kStrideHz;
    const double stance_sweep = stride * kDuty;

    const double cycle = kStrideHz * t - spec.phase;
    const double phase = cycle - std::floor(cycle);
    // Angle of the hoof (fetlock to toe) from straight down; positive points the toe forward.
    double hoof_angle = 0.0;
    Eigen::Vector3d fetlock;
    if (phase < kDuty) {
      const double s = phase / kDuty;
      hoof_angle = Lerp(0.35, -0.8, s);
      // Planted: the toe stays where it touched down.
      const double touch_time = t - phase / kStrideHz;
      const double contact_x = kSpeedMps * touch_time + pivot.x() + 0.5 * stance_sweep;
      const Eigen::Vector3d toe(contact_x, lateral, 0.0);
      const Eigen::Vector3d dir(std::sin(hoof_angle), 0.0, -std::cos(hoof_angle));
      fetlock = toe - kHoofLengthM * dir;
    } else {
      const double s = (phase - kDuty) / (1.0 - kDuty);
      const double fold = spec.fore ? -2.2 : -1.5;
      hoof_angle =
          s < 0.4 ? Lerp(-0.8, fold, Smooth(s / 0.4)) : Lerp(fold, 0.35, Smooth((s - 0.4) / 0.6));
      const double reach = 0.0;
      const double x_rel = Lerp(-0.5 * stance_sweep, 0.5 * stance_sweep + reach, Smooth(s));
      // The hoof lifts early in the swing and reaches forward low before touching down.
      const double height = (spec.fore ? 0.36 : 0.3) * std::sin(M_PI * std::pow(s, 0.7));
      // The fetlock flies forward relative to the body (which itself moves at kSpeedMps).
      fetlock =
          Eigen::Vector3d(origin.x() + pivot.x() + x_rel, lateral, kHoofLengthM * 0.9 + height);
    }
    // Two-bone IK from the pivot to the fetlock in the leg's sagittal plane (body frame).
    const Eigen::Vector3d target = rotation.transpose() * (fetlock - origin);
    Eigen::Vector3d to_target = target - pivot;
    to_target.y() = 0.0;
    const double d = std::clamp(to_target.norm(), std::abs(l1 - l2) + 1e-3, l1 + l2 - 1e-3);
    const Eigen::Vector3d e = to_target.normalized();
    const double alpha =
        std::acos(std::clamp((l1 * l1 + d * d - l2 * l2) / (2.0 * l1 * d), -1.0, 1.0));
    const double beta = spec.fore ? alpha : -alpha;
    const Eigen::Vector3d knee_dir(e.x() * std::cos(beta) - e.z() * std::sin(beta), 0.0,
                                   e.x() * std::sin(beta) + e.z() * std::cos(beta));
    const Eigen::Vector3d knee = pivot + l1 * knee_dir;
    const Eigen::Vector3d fetlock_body = pivot + d * e;
    const Eigen::Vector3d hoof_dir_body =
        rotation.transpose() * Eigen::Vector3d(std::sin(hoof_angle), 0.0, -std::cos(hoof_angle));
    // The hoof's rounded end (its cap, kHoofCapM) reaches the toe.
    const Eigen::Vector3d toe_body = fetlock_body + (kHoofLengthM - kHoofCapM) * hoof_dir_body;
    const auto w = [&](const Eigen::Vector3d& b) { return Eigen::Vector3d(origin + rotation * b); };
    emit(parts.upper, {w(top), w(pivot)}, left, ahead);
    emit(parts.middle, {w(pivot), w(knee)}, left, ahead);
    emit(parts.lower, {w(knee), w(fetlock_body)}, left, ahead);
    emit(parts.hoof, {w(fetlock_body), w(toe_body)}, left, ahead);
  }

  static int CoatTexture(TextureSink& sink, const Eigen::Vector3f& coat, std::uint64_t seed) {
    const ValueNoise noise(seed, 16, 16);
    return sink.Add(PaintTexture(256, 256, [=](double u, double v) {
      const double dapple = noise.Fbm(u * 16.0, v * 16.0, 5);
      const double fine = noise.At(u * 64.0 + 7.0, v * 64.0 + 3.0);
      return Eigen::Vector3f(coat * static_cast<float>(0.7 + 0.45 * dapple + 0.15 * fine));
    }));
  }
  static int NeckTexture(TextureSink& sink, const Eigen::Vector3f& coat,
                         const Eigen::Vector3f& mane, std::uint64_t seed) {
    const ValueNoise noise(seed, 16, 16);
    return sink.Add(PaintTexture(256, 256, [=](double u, double v) {
      const double dapple = noise.Fbm(u * 16.0, v * 16.0, 5);
      const Eigen::Vector3f c = coat * static_cast<float>(0.7 + 0.5 * dapple);
      // u = 0.25 is the crest of the neck, where the mane grows.
      const double crest = 1.0 - Step(0.06, 0.1, std::abs(u - 0.25));
      return Eigen::Vector3f(Mix(c, mane, crest));
    }));
  }
  static int HeadTexture(TextureSink& sink, const Eigen::Vector3f& coat, std::uint64_t seed) {
    const ValueNoise noise(seed, 16, 8);
    return sink.Add(PaintTexture(256, 256, [=](double u, double v) {
      Eigen::Vector3f c = coat * static_cast<float>(0.75 + 0.4 * noise.Fbm(u * 16, v * 8, 4));
      // u = 0.25 is the front of the face (a white blaze), u = 0 and 0.5 the cheeks with the
      // eyes near the top of the head, v = 1 the muzzle.
      const double blaze = (1.0 - Step(0.02, 0.035, std::abs(u - 0.25))) * Step(0.15, 0.2, v) *
                           (1.0 - Step(0.85, 0.9, v));
      c = Mix(c, {0.93F, 0.92F, 0.9F}, blaze);
      auto spot = [&](double cu, double cv, double r) {
        return 1.0 - Step(0.7 * r, r, std::hypot(u - cu, (v - cv) * 0.5));
      };
      const double eyes = std::max(spot(0.06, 0.22, 0.03), spot(0.44, 0.22, 0.03));
      const double nostrils = std::max(spot(0.18, 0.95, 0.025), spot(0.32, 0.95, 0.025));
      const double muzzle = Step(0.88, 0.95, v);
      c = Mix(c, {0.1F, 0.08F, 0.07F}, std::max({eyes, nostrils, 0.6 * muzzle}));
      return c;
    }));
  }
  static int HairTexture(TextureSink& sink, const Eigen::Vector3f& hair, std::uint64_t seed) {
    const ValueNoise noise(seed, 64, 4);
    return sink.Add(PaintTexture(256, 128, [=](double u, double v) {
      const double streak = noise.Fbm(u * 64.0, v * 4.0, 3);
      return Eigen::Vector3f(hair * static_cast<float>(0.6 + 0.9 * streak) +
                             Eigen::Vector3f::Constant(0.04F));
    }));
  }

  const StudioParams& params_;
  std::vector<Shape> shapes_;
  int body_ = 0;
  int neck_ = 0;
  int head_ = 0;
  int ears_[2] = {0, 0};
  int mane_ = 0;
  int tail_ = 0;
  std::array<LegParts, 4> legs_{};
};

}  // namespace

std::unique_ptr<SubjectModel> MakeHorse(SubjectContext& context) {
  return std::make_unique<Horse>(context);
}

}  // namespace swan::studio::internal
