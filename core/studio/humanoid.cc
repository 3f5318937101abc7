// The humanoid subject: a clothed body of smooth parts around a BVH skeleton.
//
// The body is built on the skeleton's bones, found by name (CMU "LeftUpLeg/LeftLeg/LeftFoot",
// "LeftArm/LeftForeArm/LeftHand" and the "LeftHip/LeftKnee/LeftAnkle", "LeftShoulder/LeftElbow/
// LeftWrist" families), so any y-up BVH with a conventional naming works. Every part is a tube
// along a chain of anchors rigidly attached to joints; its cross-section axes follow the joint
// that carries each bone, so the surface is a fixed function of the joint transforms and each
// (u, v) stays on the same material point while the body moves.
#include <algorithm>
#include <cctype>
#include <cmath>
#include <limits>
#include <string>

#include "core/studio/bvh.h"
#include "core/studio/studio_resources.h"
#include "core/studio/studio_subjects.h"

namespace swan::studio::internal {
namespace {

// Body height the skeleton is scaled to (metres, sole to crown).
constexpr double kBodyHeightM = 1.72;
// Root travel over the clip above which the automatic camera tracks the performer.
constexpr double kTrackingTravelM = 1.5;

std::string Lower(std::string_view text) {
  std::string out(text);
  for (auto& c : out) c = static_cast<char>(std::tolower(static_cast<unsigned char>(c)));
  return out;
}

bool Contains(const std::string& lower, std::string_view what) {
  return lower.find(what) != std::string::npos;
}

// "LeftArm", "left_arm", "LThumb", "l_hand" are left; the same with R/right are right.
bool OnSide(const std::string& name, bool left) {
  const std::string lower = Lower(name);
  const char* word = left ? "left" : "right";
  if (lower.rfind(word, 0) == 0) return true;
  const char letter = left ? 'L' : 'R';
  if (name.size() >= 2 && name[0] == letter &&
      (std::isupper(static_cast<unsigned char>(name[1])) || name[1] == '_')) {
    return true;
  }
  return Contains(lower, left ? "_l_" : "_r_");
}

bool IsDescendant(const BvhSkeleton& skeleton, int joint, int ancestor) {
  for (int j = joint; j >= 0; j = skeleton.joints[static_cast<std::size_t>(j)].parent) {
    if (j == ancestor) return true;
  }
  return false;
}

// The end site reached from `joint` by always following the first child.
int EndOf(const BvhSkeleton& skeleton, int joint) {
  int j = joint;
  while (true) {
    const auto children = skeleton.Children(j);
    if (children.empty()) return j;
    j = children.front();
  }
}

struct Limb {
  int root = -1;    // upper arm / hip (thigh start)
  int middle = -1;  // elbow / knee
  int end = -1;     // wrist / ankle
  int tip = -1;     // hand end / toe end (an end site)
  int toe = -1;     // legs: the toe joint, or -1
};

struct Rig {
  std::vector<int> spine;  // root ... head
  int branch = -1;         // spine joint the arms hang from
  int head = -1;
  int head_end = -1;
  Limb arms[2];  // left, right
  Limb legs[2];
};

Expected<Rig> FindRig(const BvhSkeleton& skeleton, const std::string& source) {
  auto missing = [&](const std::string& what) {
    return MakeError(ErrorCode::kInvalidArgument,
                     source + ": the skeleton has no joint that looks like " + what +
                         ", so the humanoid body cannot be built on it; use a BVH file with "
                         "conventionally named joints (e.g. CMU's LeftArm/LeftForeArm/LeftHand)");
  };
  auto find = [&](auto&& predicate) {
    for (std::size_t j = 0; j < skeleton.joints.size(); ++j) {
      const auto& joint = skeleton.joints[j];
      if (!joint.end_site && predicate(static_cast<int>(j), joint.name, Lower(joint.name))) {
        return static_cast<int>(j);
      }
    }
    return -1;
  };
  Rig rig;
  rig.head =
      find([](int, const std::string&, const std::string& l) { return Contains(l, "head"); });
  if (rig.head < 0) return missing("a head (a name containing 'head')");
  rig.head_end = EndOf(skeleton, rig.head);
  for (int j = rig.head; j >= 0; j = skeleton.joints[static_cast<std::size_t>(j)].parent) {
    rig.spine.insert(rig.spine.begin(), j);
  }
  for (int side = 0; side < 2; ++side) {
    const bool left = side == 0;
    const std::string side_name = left ? "left " : "right ";
    Limb arm;
    arm.middle = find([&](int, const std::string& n, const std::string& l) {
      return OnSide(n, left) && (Contains(l, "forearm") || Contains(l, "elbow"));
    });
    if (arm.middle < 0) return missing("a " + side_name + "elbow ('...ForeArm' or '...Elbow')");
    arm.end = find([&](int j, const std::string& n, const std::string& l) {
      return OnSide(n, left) && (Contains(l, "hand") || Contains(l, "wrist")) &&
             IsDescendant(skeleton, j, arm.middle);
    });
    if (arm.end < 0) return missing("a " + side_name + "wrist ('...Hand' or '...Wrist')");
    arm.root = skeleton.joints[static_cast<std::size_t>(arm.middle)].parent;
    arm.tip = EndOf(skeleton, arm.end);
    Limb leg;
    leg.end = find([&](int, const std::string& n, const std::string& l) {
      return OnSide(n, left) && (Contains(l, "foot") || Contains(l, "ankle")) &&
             !Contains(l, "toe");
    });
    if (leg.end < 0) return missing("a " + side_name + "ankle ('...Foot' or '...Ankle')");
    leg.middle = skeleton.joints[static_cast<std::size_t>(leg.end)].parent;
    leg.root = leg.middle >= 0 ? skeleton.joints[static_cast<std::size_t>(leg.middle)].parent : -1;
    if (leg.root < 0) return missing("a " + side_name + "hip above the knee");
    for (const int child : skeleton.Children(leg.end)) {
      if (!skeleton.joints[static_cast<std::size_t>(child)].end_site) {
        leg.toe = child;
        break;
      }
    }
    leg.tip = EndOf(skeleton, leg.end);
    rig.arms[side] = arm;
    rig.legs[side] = leg;
  }
  // The arms hang from the deepest spine joint that is an ancestor of both upper arms.
  for (const int j : rig.spine) {
    if (IsDescendant(skeleton, rig.arms[0].root, j) &&
        IsDescendant(skeleton, rig.arms[1].root, j)) {
      rig.branch = j;
    }
  }
  if (rig.branch < 0) return missing("a chest joint both arms hang from");
  return rig;
}

// A point rigidly attached to a joint: joint's world transform applied to `local` (file units).
struct Anchor {
  int joint = 0;
  Eigen::Vector3d local = Eigen::Vector3d::Zero();
  bool is_virtual = false;
};

struct PartSpec {
  int id = 0;
  int texture = -1;
  std::vector<Anchor> chain;
  std::vector<int> owners;           // per bone: the joint whose rotation carries it
  std::vector<double> rest_lengths;  // metres
  std::vector<ProfileRing> profile;  // metres
  int segments = 24;
  double exponent = 1.0;
};

struct Clothes {
  Eigen::Vector3f shirt;
  Eigen::Vector3f trousers;
  Eigen::Vector3f skin;
  Eigen::Vector3f hair;
  Eigen::Vector3f shoes;
};

class Humanoid final : public SubjectModel {
 public:
  Humanoid(BvhSkeleton skeleton, const Rig& rig, SubjectContext& context)
      : skeleton_(std::move(skeleton)) {
    const auto& params = context.params;
    rest_ = ForwardKinematics(skeleton_, RestPose(skeleton_));
    const double top = rest_[static_cast<std::size_t>(rig.head_end)].translation().y();
    double bottom = top;
    for (const auto& limb : rig.legs) {
      bottom = std::min(bottom, rest_[static_cast<std::size_t>(limb.tip)].translation().y());
      bottom = std::min(bottom, rest_[static_cast<std::size_t>(limb.end)].translation().y());
    }
    // The crown sits about 1 cm above the head's end site and the sole 4 cm below the ankle line.
    scale_ = kBodyHeightM / std::max(top - bottom, 1e-9) * 0.97;

    const auto poses = ResampleMotion(skeleton_, params.fps, params.frames, params.mocap_start_s,
                                      params.motion_speed);
    frames_.reserve(poses.size());
    for (const auto& pose : poses) frames_.push_back(ForwardKinematics(skeleton_, pose));
    Place(rig);
    Dress(rig, context);
  }

  std::vector<SurfaceMesh> Pose(int frame) const override {
    const auto& world = frames_[static_cast<std::size_t>(frame)];
    std::vector<SurfaceMesh> meshes;
    meshes.reserve(specs_.size());
    for (const auto& spec : specs_) {
      std::vector<Eigen::Vector3d> points;
      points.reserve(spec.chain.size());
      for (const auto& anchor : spec.chain) points.push_back(AnchorWorld(world, anchor));
      BoneChain chain;
      chain.points = points;
      for (std::size_t b = 0; b + 1 < points.size(); ++b) {
        const Eigen::Matrix3d rotation =
            rotation_ * world[static_cast<std::size_t>(spec.owners[b])].linear();
        chain.frames.emplace_back(
            FrameAlong(points[b + 1] - points[b], rotation * kRestRight, rotation * kRestForward));
      }
      const auto rings = BentTube(spec.profile, chain, spec.rest_lengths);
      meshes.push_back(TubeMesh(rings, spec.segments, spec.exponent, spec.id, spec.texture));
    }
    return meshes;
  }

  CameraStyle Camera() const override {
    CameraStyle style;
    style.azimuth_deg = 18.0;
    style.elevation_deg = 5.0;
    style.fill = 0.88;
    style.min_eye_height_m = 0.8;
    // A performer who travels across the set (01_01's jumps) is followed; one who stays put
    // (the boxer) is filmed from a fixed camera.
    style.tracking = travel_m_ > kTrackingTravelM;
    return style;
  }
  Habitat Home() const override { return Habitat::kLand; }

 private:
  // In the file's rest frame (y up, facing +z): the character's right and forward.
  static inline const Eigen::Vector3d kRestRight = -Eigen::Vector3d::UnitX();
  static inline const Eigen::Vector3d kRestForward = Eigen::Vector3d::UnitZ();

  Eigen::Vector3d AnchorWorld(const std::vector<Eigen::Isometry3d>& world,
                              const Anchor& anchor) const {
    const Eigen::Vector3d file = world[static_cast<std::size_t>(anchor.joint)] * anchor.local;
    return scale_ * (rotation_ * file) + translation_;
  }

  // Turns the file's y-up frame into the world's z-up frame, turns the performer to face the
  // camera (or to travel across the picture when the motion travels), centres the motion on the
  // origin and stands the lowest sole of the clip on the ground.
  void Place(const Rig& rig) {
    Eigen::Matrix3d y_up_to_z_up;
    y_up_to_z_up << 1, 0, 0, 0, 0, -1, 0, 1, 0;
    const int root = 0;
    Eigen::Vector3d first = y_up_to_z_up * frames_.front()[root].translation();
    Eigen::Vector3d last = y_up_to_z_up * frames_.back()[root].translation();
    const Eigen::Vector3d travel = last - first;
    double yaw = 0.0;
    travel_m_ = std::hypot(travel.x(), travel.y()) * scale_;
    if (travel_m_ > 1.0) {
      // Travel along +x, across the picture.
      yaw = -std::atan2(travel.y(), travel.x());
    } else {
      // Face the camera (-y), averaging the facing direction over the clip.
      Eigen::Vector3d facing = Eigen::Vector3d::Zero();
      for (const auto& world : frames_) {
        facing += y_up_to_z_up * (world[root].linear() * kRestForward);
      }
      yaw = -M_PI / 2.0 - std::atan2(facing.y(), facing.x());
    }
    rotation_ = Eigen::AngleAxisd(yaw, Eigen::Vector3d::UnitZ()).toRotationMatrix() * y_up_to_z_up;
    Eigen::Vector3d mean = Eigen::Vector3d::Zero();
    double lowest = std::numeric_limits<double>::infinity();
    for (const auto& world : frames_) {
      mean += scale_ * (rotation_ * world[root].translation());
      for (const auto& leg : rig.legs) {
        const double ankle =
            scale_ * (rotation_ * world[static_cast<std::size_t>(leg.end)].translation()).z();
        const double tip =
            scale_ * (rotation_ * world[static_cast<std::size_t>(leg.tip)].translation()).z();
        lowest = std::min({lowest, ankle - 0.05, tip - 0.022});
      }
    }
    mean /= static_cast<double>(std::max<std::size_t>(frames_.size(), 1));
    translation_ = Eigen::Vector3d(-mean.x(), -mean.y(), -lowest);
  }

  Anchor JointAnchor(int joint) const { return Anchor{joint, Eigen::Vector3d::Zero(), false}; }
  // A virtual point at `rest_point` (file frame, rest pose) carried by `joint`.
  Anchor VirtualAnchor(int joint, const Eigen::Vector3d& rest_point) const {
    const auto& rest = rest_[static_cast<std::size_t>(joint)];
    return Anchor{joint, rest.inverse() * rest_point, true};
  }
  Eigen::Vector3d RestPoint(const Anchor& anchor) const {
    return rest_[static_cast<std::size_t>(anchor.joint)] * anchor.local;
  }

  // Completes a spec from its chain: owners, rest lengths.
  PartSpec MakeSpec(int id, int texture, std::vector<Anchor> chain) const {
    PartSpec spec;
    spec.id = id;
    spec.texture = texture;
    // Drop anchors that coincide with the previous one (zero-length bones such as CMU's
    // LowerBack or Neck).
    std::vector<Anchor> kept;
    for (const auto& anchor : chain) {
      if (!kept.empty() && (RestPoint(anchor) - RestPoint(kept.back())).norm() * scale_ < 1e-4) {
        continue;
      }
      kept.push_back(anchor);
    }
    spec.chain = kept;
    for (std::size_t b = 0; b + 1 < kept.size(); ++b) {
      const Anchor& end = kept[b + 1];
      const int parent = skeleton_.joints[static_cast<std::size_t>(end.joint)].parent;
      spec.owners.push_back(end.is_virtual || parent < 0 ? end.joint : parent);
      spec.rest_lengths.push_back((RestPoint(kept[b + 1]) - RestPoint(kept[b])).norm() * scale_);
    }
    return spec;
  }

  static double TotalLength(const PartSpec& spec) {
    double total = 0.0;
    for (const double length : spec.rest_lengths) total += length;
    return total;
  }

  // A limb between two anchors, tapering from radius r0 to r1 (b = a * flat), with caps.
  void AddLimb(const std::string& name, int texture, std::vector<Anchor> chain, double r0,
               double r1, double flat, double cap0, double cap1) {
    const int id = AddPart(name);
    PartSpec spec = MakeSpec(id, texture, std::move(chain));
    const double length = TotalLength(spec);
    const ProfileRing control[] = {
        {0.0, r0, r0 * flat},
        {0.3 * length, 0.5 * (r0 + r1) * 1.04 + 0.02 * (r0 - r1), 0.5 * (r0 + r1) * flat},
        {length, r1, r1 * flat}};
    spec.profile = CappedProfile(control, 14, cap0, cap1, 5);
    spec.segments = 24;
    specs_.push_back(std::move(spec));
  }

  void Dress(const Rig& rig, SubjectContext& context) {
    Clothes clothes{PickColor(context.colors, 0, {0.72F, 0.16F, 0.12F}),
                    PickColor(context.colors, 1, {0.16F, 0.22F, 0.42F}),
                    {0.84F, 0.63F, 0.50F},
                    {0.20F, 0.12F, 0.07F},
                    {0.90F, 0.90F, 0.88F}};
    Rng& rng = context.rng;
    const std::uint64_t seed = rng.NextU64();

    // Torso: from the hip joints' midpoint up the spine to the shoulders' midpoint.
    const auto rest = [&](int joint) {
      return rest_[static_cast<std::size_t>(joint)].translation();
    };
    const Eigen::Vector3d hips_mid = 0.5 * (rest(rig.legs[0].root) + rest(rig.legs[1].root));
    const Eigen::Vector3d shoulders_mid = 0.5 * (rest(rig.arms[0].root) + rest(rig.arms[1].root));
    const Anchor torso_top = VirtualAnchor(rig.branch, shoulders_mid);
    std::vector<Anchor> torso_chain = {VirtualAnchor(rig.spine.front(), hips_mid)};
    for (const int j : rig.spine) {
      torso_chain.push_back(JointAnchor(j));
      if (j == rig.branch) break;
    }
    torso_chain.push_back(torso_top);
    const double hip_half = 0.5 * (rest(rig.legs[0].root) - rest(rig.legs[1].root)).norm() * scale_;
    const double shoulder_half =
        0.5 * (rest(rig.arms[0].root) - rest(rig.arms[1].root)).norm() * scale_;

    const double cap_bottom = 0.085;
    const double cap_top = 0.05;
    {
      const int id = AddPart("torso");
      PartSpec probe = MakeSpec(id, -1, torso_chain);
      const double length = TotalLength(probe);
      const double v_waist = (0.36 * length + cap_bottom) / (length + cap_bottom + cap_top);
      const double v_belt = 0.025 / (length + cap_bottom + cap_top);
      const double pelvis = std::max(0.15, hip_half + 0.075);
      const double chest = std::max(0.15, 0.82 * shoulder_half);
      const ProfileRing control[] = {{0.0, pelvis, 0.105},
                                     {0.18 * length, pelvis * 1.03, 0.11},
                                     {0.45 * length, 0.85 * std::min(pelvis, chest), 0.095},
                                     {0.72 * length, chest, 0.115},
                                     {0.9 * length, chest * 1.03, 0.105},
                                     {length, chest * 0.92, 0.085}};
      probe.profile = CappedProfile(control, 26, cap_bottom, cap_top, 6);
      probe.segments = 48;
      probe.exponent = 0.9;
      const ValueNoise noise(seed ^ 0x11, 16, 16);
      const Clothes c = clothes;
      probe.texture = context.textures.Add(PaintTexture(512, 512, [=](double u, double v) {
        const double grain = noise.Fbm(u * 16.0, v * 16.0, 4);
        if (v < v_waist - v_belt) return Trousers(c.trousers, noise, u, v);
        if (v < v_waist)
          return Eigen::Vector3f(Mix({0.12F, 0.08F, 0.05F}, {0.3F, 0.2F, 0.1F}, grain));
        return Shirt(c.shirt, noise, u, v, 14.0);
      }));
      specs_.push_back(std::move(probe));
    }

    const int skin = SkinTexture(clothes.skin, seed ^ 0x22, context.textures);
    // Neck: from the shoulders' midpoint up the spine to the head joint.
    {
      std::vector<Anchor> chain = {torso_top};
      const double top_height = shoulders_mid.y();
      bool above = false;
      for (const int j : rig.spine) {
        if (j == rig.branch) above = true;
        if (above && j != rig.branch && rest(j).y() > top_height + 1e-6) {
          chain.push_back(JointAnchor(j));
        }
      }
      if (chain.back().joint != rig.head || chain.back().is_virtual) {
        chain.push_back(JointAnchor(rig.head));
      }
      AddLimb("neck", skin, chain, 0.056, 0.05, 1.0, 0.03, 0.04);
    }
    // Head: an ellipsoid from below the head joint to just above the head's end site.
    {
      const int id = AddPart("head");
      PartSpec spec = MakeSpec(id, -1, {JointAnchor(rig.head), JointAnchor(rig.head_end)});
      const double length = TotalLength(spec);
      const double height = 0.235;
      spec.profile =
          EllipsoidProfile(length + 0.012 - 0.5 * height, 0.5 * height, 0.078, 0.098, 22, 0.85);
      spec.segments = 40;
      spec.texture = HeadTexture(clothes, seed ^ 0x33, context.textures);
      specs_.push_back(std::move(spec));
    }
    const int sleeve = SleeveTexture(clothes.shirt, seed ^ 0x44, context.textures);
    const int trouser = TrouserTexture(clothes.trousers, seed ^ 0x55, context.textures);
    const int shoe = ShoeTexture(clothes.shoes, seed ^ 0x66, context.textures);
    const char* sides[2] = {"left_", "right_"};
    for (int side = 0; side < 2; ++side) {
      const Limb& arm = rig.arms[side];
      const std::string s = sides[side];
      AddLimb(s + "shoulder", sleeve, {torso_top, JointAnchor(arm.root)}, 0.06, 0.056, 0.9, 0.03,
              0.05);
      AddLimb(s + "upper_arm", sleeve, {JointAnchor(arm.root), JointAnchor(arm.middle)}, 0.052,
              0.041, 1.0, 0.045, 0.04);
      AddLimb(s + "forearm", skin, {JointAnchor(arm.middle), JointAnchor(arm.end)}, 0.041, 0.030,
              0.88, 0.04, 0.03);
      // Hand: a flattened ellipsoid along the wrist-to-fingers direction, of a human size
      // whatever the file's hand bones measure.
      {
        const int id = AddPart(s + "hand");
        PartSpec spec = MakeSpec(id, skin, {JointAnchor(arm.end), JointAnchor(arm.tip)});
        spec.profile = EllipsoidProfile(0.085, 0.1, 0.046, 0.022, 16, 0.8);
        spec.segments = 20;
        specs_.push_back(std::move(spec));
      }
    }
    for (int side = 0; side < 2; ++side) {
      const Limb& leg = rig.legs[side];
      const std::string s = sides[side];
      AddLimb(s + "thigh", trouser, {JointAnchor(leg.root), JointAnchor(leg.middle)}, 0.088, 0.058,
              1.0, 0.07, 0.05);
      AddLimb(s + "shin", trouser, {JointAnchor(leg.middle), JointAnchor(leg.end)}, 0.058, 0.042,
              1.0, 0.05, 0.04);
      {
        const int id = AddPart(s + "foot");
        std::vector<Anchor> chain = {JointAnchor(leg.end)};
        if (leg.toe >= 0) chain.push_back(JointAnchor(leg.toe));
        chain.push_back(JointAnchor(leg.tip));
        PartSpec spec = MakeSpec(id, shoe, chain);
        const double length = TotalLength(spec);
        // The shoe reaches 7 cm behind the ankle (heel) and 1 cm past the toe's end site.
        const ProfileRing control[] = {{-0.07, 0.038, 0.05},
                                       {0.0, 0.042, 0.05},
                                       {0.6 * length, 0.05, 0.035},
                                       {length, 0.042, 0.022}};
        spec.profile = CappedProfile(control, 14, 0.03, 0.03, 4);
        spec.segments = 24;
        spec.exponent = 0.7;
        specs_.push_back(std::move(spec));
      }
    }
  }

  static Eigen::Vector3f Shirt(const Eigen::Vector3f& base, const ValueNoise& noise, double u,
                               double v, double stripes) {
    const double grain = noise.Fbm(u * 24.0, v * 24.0, 4);
    const double band =
        0.5 + 0.5 * std::sin(2.0 * M_PI * stripes * v + 3.0 * noise.At(u * 8, v * 4));
    const Eigen::Vector3f light = Mix(base, {1.0F, 1.0F, 1.0F}, 0.45);
    return Mix(base, light, Step(0.55, 0.7, band)) * static_cast<float>(0.8 + 0.4 * grain);
  }
  static Eigen::Vector3f Trousers(const Eigen::Vector3f& base, const ValueNoise& noise, double u,
                                  double v) {
    const double grain = noise.Fbm(u * 48.0, v * 32.0, 3);
    const double seam = std::min(std::abs(u - 0.0), std::min(std::abs(u - 0.5), std::abs(u - 1.0)));
    const Eigen::Vector3f cloth = base * static_cast<float>(0.7 + 0.6 * grain);
    return Mix(cloth, Mix(base, {0.9F, 0.85F, 0.6F}, 0.6), 1.0 - Step(0.004, 0.009, seam));
  }

  static int SkinTexture(const Eigen::Vector3f& skin, std::uint64_t seed, TextureSink& sink) {
    const ValueNoise noise(seed, 8, 8);
    return sink.Add(PaintTexture(128, 128, [=](double u, double v) {
      return Eigen::Vector3f(skin * static_cast<float>(0.9 + 0.2 * noise.Fbm(u * 8, v * 8, 3)));
    }));
  }
  static int SleeveTexture(const Eigen::Vector3f& shirt, std::uint64_t seed, TextureSink& sink) {
    const ValueNoise noise(seed, 8, 8);
    return sink.Add(PaintTexture(256, 256, [=](double u, double v) {
      if (v > 0.86 && v < 0.93) return Eigen::Vector3f(Mix(shirt, {1.0F, 1.0F, 1.0F}, 0.7));
      return Shirt(shirt, noise, u, v, 5.0);
    }));
  }
  static int TrouserTexture(const Eigen::Vector3f& trousers, std::uint64_t seed,
                            TextureSink& sink) {
    const ValueNoise noise(seed, 48, 32);
    return sink.Add(PaintTexture(
        256, 256, [=](double u, double v) { return Trousers(trousers, noise, u, v); }));
  }
  static int ShoeTexture(const Eigen::Vector3f& shoes, std::uint64_t seed, TextureSink& sink) {
    const ValueNoise noise(seed, 8, 8);
    return sink.Add(PaintTexture(128, 128, [=](double u, double v) {
      // Ring frames of the foot have y pointing down: u = 0.25 is the sole.
      const double sole = 1.0 - Step(0.1, 0.14, std::abs(u - 0.25));
      const double lace = (1.0 - Step(0.05, 0.08, std::abs(u - 0.75))) * Step(0.45, 0.5, v) *
                          (1.0 - Step(0.8, 0.85, v)) *
                          (0.5 + 0.5 * std::sin(2.0 * M_PI * 12.0 * v));
      Eigen::Vector3f c = shoes * static_cast<float>(0.85 + 0.3 * noise.Fbm(u * 8, v * 8, 3));
      c = Mix(c, {0.12F, 0.12F, 0.14F}, sole);
      return Eigen::Vector3f(Mix(c, {0.2F, 0.2F, 0.7F}, lace));
    }));
  }
  static int HeadTexture(const Clothes& clothes, std::uint64_t seed, TextureSink& sink) {
    const ValueNoise noise(seed, 32, 16);
    return sink.Add(PaintTexture(512, 256, [=](double u, double v) {
      // Ring frames of the head: u = 0.25 faces forward, v runs from the chin to the crown.
      const double du = u - 0.25;
      Eigen::Vector3f c =
          clothes.skin * static_cast<float>(0.92 + 0.16 * noise.Fbm(u * 32, v * 16, 3));
      auto spot = [&](double cu, double cv, double ru, double rv) {
        const double d = std::hypot((u - cu) / ru, (v - cv) / rv);
        return 1.0 - Step(0.8, 1.0, d);
      };
      const double eyes =
          std::max(spot(0.25 - 0.05, 0.58, 0.018, 0.03), spot(0.25 + 0.05, 0.58, 0.018, 0.03));
      const double brows = std::max(spot(0.2, 0.66, 0.03, 0.012), spot(0.3, 0.66, 0.03, 0.012));
      const double mouth = spot(0.25, 0.33, 0.035, 0.014);
      c = Mix(c, {0.95F, 0.95F, 0.95F},
              std::max(spot(0.2, 0.58, 0.028, 0.036), spot(0.3, 0.58, 0.028, 0.036)));
      c = Mix(c, {0.12F, 0.08F, 0.05F}, std::max(eyes, brows));
      c = Mix(c, {0.65F, 0.25F, 0.25F}, mouth);
      const double streak = noise.Fbm(u * 64.0, v * 4.0, 3);
      const Eigen::Vector3f hair = clothes.hair * static_cast<float>(0.7 + 0.6 * streak);
      // Hair: the crown all around, down the back of the head, a fringe at the forehead.
      const double back = 1.0 - Step(0.12, 0.18, std::abs(std::abs(du) - 0.5));
      const double hairline = 0.74 - 0.36 * back + 0.03 * std::sin(2 * M_PI * 6 * u);
      return Eigen::Vector3f(Mix(c, hair, Step(hairline - 0.01, hairline + 0.01, v)));
    }));
  }

  BvhSkeleton skeleton_;
  std::vector<Eigen::Isometry3d> rest_;
  std::vector<std::vector<Eigen::Isometry3d>> frames_;  // per output frame, file frame
  double scale_ = 1.0;
  double travel_m_ = 0.0;
  Eigen::Matrix3d rotation_ = Eigen::Matrix3d::Identity();
  Eigen::Vector3d translation_ = Eigen::Vector3d::Zero();
  std::vector<PartSpec> specs_;
};

}  // namespace

Expected<std::unique_ptr<SubjectModel>> MakeHumanoid(SubjectContext& context) {
  const std::filesystem::path requested(context.params.mocap_file);
  std::filesystem::path path = requested;
  if (!requested.has_parent_path()) {
    auto found = FindStudioResource(std::filesystem::path("mocap") / requested);
    if (!found) return tl::unexpected(found.error());
    path = *found;
  }
  auto skeleton = LoadBvh(path);
  if (!skeleton) return tl::unexpected(skeleton.error());
  auto rig = FindRig(*skeleton, path.filename().string());
  if (!rig) return tl::unexpected(rig.error());
  return std::make_unique<Humanoid>(std::move(*skeleton), *rig, context);
}

}  // namespace swan::studio::internal
