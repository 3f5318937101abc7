// The whale subject: a 13 m humpback breaching through the sea surface (the plane z = 0).
//
// Motion: the whale rises steeply from below, so at the start nothing of it is above the water
// and the visible area grows from zero; its centre of mass follows a ballistic arc (with a
// gravity slowed to 4 m/s^2 so the 5 s clip holds the whole breach), it pitches over from 75
// degrees nose-up to lying flat, rolls about its long axis by up to 160 degrees (the white belly
// and the long flippers turn into view and the dark back out of it) and falls back. The water
// plane hides whatever is below it, so the mask is exactly the part above the water line.
#include <algorithm>
#include <cmath>

#include "core/studio/studio_subjects.h"

namespace swan::studio::internal {
namespace {

constexpr double kLengthM = 11.2;      // rostrum to tail stock (flukes extend beyond)
constexpr double kComFromHeadM = 4.8;  // centre of mass behind the rostrum
constexpr double kGravityMps2 = 5.0;
constexpr double kLaunchS = 0.25;  // when the rostrum breaks the surface
constexpr double kApexComM = 3.2;  // height of the centre of mass at the apex
constexpr double kStartPitchRad = 75.0 * M_PI / 180.0;

double Smooth(double x) {
  x = std::clamp(x, 0.0, 1.0);
  return x * x * (3.0 - 2.0 * x);
}

class Whale final : public SubjectModel {
 public:
  explicit Whale(SubjectContext& context) : params_(context.params) {
    const Eigen::Vector3f back = PickColor(context.colors, 0, {0.10F, 0.11F, 0.13F});
    const Eigen::Vector3f belly = PickColor(context.colors, 1, {0.86F, 0.86F, 0.84F});
    const std::uint64_t seed = context.rng.NextU64();
    TextureSink& sink = context.textures;
    body_texture_ = BodyTexture(sink, back, belly, seed);
    fin_texture_ = FinTexture(sink, back, belly, seed ^ 0x7);
    body_ = AddPart("body");
    flippers_[0] = AddPart("left_flipper");
    flippers_[1] = AddPart("right_flipper");
    flukes_ = AddPart("flukes");
    dorsal_ = AddPart("dorsal_fin");

    const ProfileRing body[] = {{0.0, 0.62, 0.42},  {1.0, 1.05, 0.8},      {2.5, 1.4, 1.2},
                                {4.5, 1.5, 1.45},   {6.5, 1.3, 1.3},       {8.5, 0.85, 0.95},
                                {10.0, 0.42, 0.62}, {kLengthM, 0.26, 0.42}};
    body_profile_ = CappedProfile(body, 40, 0.55, 0.3, 7);
    const ProfileRing flipper[] = {
        {0.0, 0.45, 0.13}, {0.9, 0.55, 0.12}, {2.4, 0.36, 0.08}, {3.7, 0.16, 0.04}};
    flipper_profile_ = CappedProfile(flipper, 18, 0.12, 0.15, 4);
    const ProfileRing fluke[] = {{0.0, 0.14, 0.03},
                                 {1.2, 0.48, 0.07},
                                 {2.25, 0.62, 0.14},
                                 {3.3, 0.48, 0.07},
                                 {4.5, 0.14, 0.03}};
    fluke_profile_ = CappedProfile(fluke, 24, 0.1, 0.1, 3);
    const ProfileRing fin[] = {{0.0, 0.12, 0.45}, {0.45, 0.05, 0.12}};
    fin_profile_ = CappedProfile(fin, 6, 0.15, 0.06, 3);
  }

  std::vector<SurfaceMesh> Pose(int frame) const override {
    const double t = frame / params_.fps * params_.motion_speed;
    const BodyState state = State(t);
    std::vector<SurfaceMesh> meshes;
    meshes.reserve(Parts().size());

    const Eigen::Vector3d left = state.rotation * Eigen::Vector3d::UnitY();
    const Eigen::Vector3d dorsal = state.rotation * Eigen::Vector3d::UnitZ();
    const Eigen::Vector3d forward = state.rotation * Eigen::Vector3d::UnitX();
    // Spine from the rostrum (s = 0) to the tail stock, flexing as the tail lags.
    auto spine_local = [&](double s) {
      const double behind = s - kComFromHeadM;
      return Eigen::Vector3d(-behind, 0.0, state.flex * behind * behind);
    };
    auto to_world = [&](const Eigen::Vector3d& local) {
      return Eigen::Vector3d(state.com + state.rotation * local);
    };
    std::vector<Eigen::Vector3d> spine;
    std::vector<double> lengths;
    constexpr int kBones = 8;
    for (int k = 0; k <= kBones; ++k) spine.push_back(to_world(spine_local(kLengthM * k / kBones)));
    for (int k = 0; k < kBones; ++k) lengths.push_back((spine[k + 1] - spine[k]).norm());
    // Ring frames: x to the whale's left, z towards the tail, so y = z x x points to the belly.
    meshes.push_back(TubeMesh(BentTube(body_profile_, ChainThrough(spine, left, dorsal), lengths),
                              56, 1.0, body_, body_texture_));

    // Flippers: long, held out sideways and sweeping slowly.
    for (int side = 0; side < 2; ++side) {
      const double s = side == 0 ? 1.0 : -1.0;
      const double sweep = state.flipper;
      const Eigen::Vector3d root(kComFromHeadM - 3.2, 1.05 * s, -0.75);
      const Eigen::Vector3d out(-0.55 - 0.3 * sweep, 0.75 * s, -0.35 + 0.25 * sweep);
      const Eigen::Vector3d dir = out.normalized();
      std::vector<Eigen::Vector3d> chain = {
          to_world(root), to_world(root + 1.6 * dir),
          to_world(root + 3.7 * (dir + Eigen::Vector3d(-0.12, 0, 0)).normalized())};
      std::vector<double> flipper_lengths = {(chain[1] - chain[0]).norm(),
                                             (chain[2] - chain[1]).norm()};
      meshes.push_back(TubeMesh(
          BentTube(flipper_profile_, ChainThrough(chain, forward, dorsal), flipper_lengths), 20,
          1.0, flippers_[side], fin_texture_));
    }
    // Flukes: a swept-back wing across the tail stock, beating with the flex.
    {
      const Eigen::Vector3d center = spine_local(kLengthM + 0.25);
      const double lift = 0.4 * state.flex / 0.01;
      std::vector<Eigen::Vector3d> chain = {to_world(center + Eigen::Vector3d(-0.9, 2.25, lift)),
                                            to_world(center),
                                            to_world(center + Eigen::Vector3d(-0.9, -2.25, lift))};
      std::vector<double> fluke_lengths = {(chain[1] - chain[0]).norm(),
                                           (chain[2] - chain[1]).norm()};
      meshes.push_back(
          TubeMesh(BentTube(fluke_profile_, ChainThrough(chain, forward, dorsal), fluke_lengths),
                   20, 1.0, flukes_, fin_texture_));
    }
    // A small dorsal hump two thirds of the way back.
    {
      const double s = 7.6;
      const Eigen::Vector3d base = spine_local(s) + Eigen::Vector3d(0.0, 0.0, 0.95);
      std::vector<Eigen::Vector3d> chain = {to_world(base),
                                            to_world(base + Eigen::Vector3d(-0.35, 0.0, 0.35))};
      std::vector<double> fin_lengths = {(chain[1] - chain[0]).norm()};
      meshes.push_back(
          TubeMesh(BentTube(fin_profile_, ChainThrough(chain, left, forward), fin_lengths), 12, 1.0,
                   dorsal_, body_texture_));
    }
    return meshes;
  }

  // Only what is above the water needs to be in view; before the whale surfaces the camera
  // frames the spot where it will.
  Eigen::AlignedBox3d FramingBox(int frame) const override {
    Eigen::AlignedBox3d box;
    for (const auto& mesh : Pose(frame)) {
      for (const auto& p : mesh.positions) {
        if (p.z() > 0.0F) box.extend(p.cast<double>());
      }
    }
    const BodyState start = State(0.0);
    box.extend(Eigen::Vector3d(start.com.x() - 2.0, -2.0, 0.0));
    box.extend(Eigen::Vector3d(start.com.x() + 2.0, 2.0, 1.0));
    return box;
  }

  CameraStyle Camera() const override {
    CameraStyle style;
    style.azimuth_deg = 8.0;
    style.elevation_deg = -4.0;
    style.fill = 0.85;
    style.min_eye_height_m = 1.5;
    return style;
  }
  Habitat Home() const override { return Habitat::kSea; }

 private:
  struct BodyState {
    Eigen::Vector3d com;
    Eigen::Matrix3d rotation;  // body frame: x to the head, y left, z dorsal
    double flex = 0.0;         // tail curvature (1/m)
    double flipper = 0.0;      // flipper sweep in [-1, 1]
  };

  static BodyState State(double t) {
    BodyState state;
    // Launch speed for the apex height from the launch height (centre of mass when the rostrum
    // breaks the surface).
    const double launch_com = -kComFromHeadM * std::sin(kStartPitchRad);
    const double v0 = std::sqrt(2.0 * kGravityMps2 * (kApexComM - launch_com));
    const double tau = t - kLaunchS;
    double z = launch_com + v0 * tau - 0.5 * kGravityMps2 * tau * tau;
    // Below the surface before the launch (tau < 0) it rises at the launch speed; after falling
    // back it is slowed by the water and floats up.
    const double land =
        (v0 + std::sqrt(v0 * v0 + 2.0 * kGravityMps2 * (launch_com + 1.0))) / kGravityMps2;
    if (tau > land) {
      const double after = tau - land;
      const double z_land = launch_com + v0 * land - 0.5 * kGravityMps2 * land * land;
      z = z_land - 0.4 * (1.0 - std::exp(-after * 1.5));
    }
    const double x = 1.6 * tau;
    state.com = Eigen::Vector3d(x, 0.0, z);
    const double progress = Smooth((tau - 0.3) / 3.6);
    const double pitch = kStartPitchRad - (kStartPitchRad + 12.0 * M_PI / 180.0) * progress;
    const double roll = 160.0 * M_PI / 180.0 * Smooth((tau - 0.4) / 3.2);
    state.rotation = (Eigen::AngleAxisd(-pitch, Eigen::Vector3d::UnitY()) *
                      Eigen::AngleAxisd(roll, Eigen::Vector3d::UnitX()))
                         .toRotationMatrix();
    state.flex = 0.012 * std::sin(2.0 * M_PI * 0.45 * t + 0.6);
    state.flipper = std::sin(2.0 * M_PI * 0.35 * t);
    return state;
  }

  static int BodyTexture(TextureSink& sink, const Eigen::Vector3f& back,
                         const Eigen::Vector3f& belly, std::uint64_t seed) {
    const ValueNoise noise(seed, 32, 32);
    return sink.Add(PaintTexture(1024, 512, [=](double u, double v) {
      // u = 0.25 is the belly, u = 0.75 the back; v runs from the rostrum to the tail.
      const double from_belly = std::abs(u - 0.25) * 2.0;  // 0 belly .. 1 back
      const double mottle = noise.Fbm(u * 32.0, v * 32.0, 5);
      const double edge = 0.42 + 0.12 * (mottle - 0.5) + 0.08 * std::sin(2 * M_PI * 3 * v);
      Eigen::Vector3f c = Mix(belly, back, Step(edge - 0.05, edge + 0.05, from_belly));
      c *= static_cast<float>(0.8 + 0.4 * mottle);
      // Ventral pleats from the throat to the navel.
      const double pleat = 0.5 + 0.5 * std::cos(2.0 * M_PI * 70.0 * u);
      const double pleat_zone =
          (1.0 - Step(0.3, 0.4, from_belly)) * Step(0.02, 0.06, v) * (1.0 - Step(0.4, 0.48, v));
      c = Mix(c, c * 0.45F, pleat_zone * Step(0.6, 0.9, pleat));
      // Tubercles on the head and scars along the back.
      const double bumps = noise.At(u * 96.0 + 11.0, v * 128.0 + 5.0);
      c = Mix(c, c * 0.5F, (1.0 - Step(0.1, 0.14, v)) * Step(0.75, 0.85, bumps));
      // Pale scratches and barnacle spots on the back.
      const double spots = noise.At(u * 160.0 + 3.0, v * 220.0 + 1.0);
      c = Mix(c, {0.6F, 0.6F, 0.58F}, 0.5 * Step(0.93, 0.96, spots) * Step(0.6, 0.8, from_belly));
      return c;
    }));
  }
  static int FinTexture(TextureSink& sink, const Eigen::Vector3f& back,
                        const Eigen::Vector3f& belly, std::uint64_t seed) {
    const ValueNoise noise(seed, 16, 16);
    return sink.Add(PaintTexture(256, 256, [=](double u, double v) {
      const double n = noise.Fbm(u * 16.0, v * 16.0, 5);
      // Humpback flippers and flukes: mostly white, mottled dark on the upper side (u near 0.75).
      const double upper = 0.5 + 0.5 * std::sin(2.0 * M_PI * (u - 0.5));
      return Eigen::Vector3f(Mix(belly, back, Step(0.55, 0.7, 0.6 * n + 0.5 * upper)) *
                             static_cast<float>(0.85 + 0.3 * n));
    }));
  }

  const StudioParams& params_;
  int body_texture_ = -1;
  int fin_texture_ = -1;
  int body_ = 0;
  int flippers_[2] = {0, 0};
  int flukes_ = 0;
  int dorsal_ = 0;
  std::vector<ProfileRing> body_profile_;
  std::vector<ProfileRing> flipper_profile_;
  std::vector<ProfileRing> fluke_profile_;
  std::vector<ProfileRing> fin_profile_;
};

}  // namespace

std::unique_ptr<SubjectModel> MakeWhale(SubjectContext& context) {
  return std::make_unique<Whale>(context);
}

}  // namespace swan::studio::internal
