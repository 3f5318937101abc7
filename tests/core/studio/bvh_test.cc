#include "core/studio/bvh.h"

#include <gtest/gtest.h>

#include <cmath>
#include <fstream>
#include <sstream>
#include <string>
#include <vector>

#include "core/common/atomic_file.h"
#include "core/studio/studio_resources.h"
#include "tests/support/temp_dir.h"

namespace swan::studio {
namespace {

// Forward kinematics here and in the library differ only by rounding.
constexpr double kFkToleranceUnits = 1e-6;
// Frame times are written with 5 to 7 significant digits.
constexpr double kFrameTimeTolerance = 1e-9;

std::string ShippedPath(const std::string& name) {
  auto path = FindStudioResource("mocap/" + name);
  EXPECT_TRUE(path) << (path ? "" : path.error().message);
  return path ? path->string() : std::string();
}

// The numbers of frame `frame`'s line, read straight from the file text.
std::vector<double> RawFrameValues(const std::string& path, int frame) {
  std::ifstream in(path);
  std::string line;
  while (std::getline(in, line)) {
    if (line.rfind("Frame Time", 0) == 0) break;
  }
  for (int f = 0; f <= frame; ++f) std::getline(in, line);
  std::vector<double> values;
  std::istringstream row(line);
  double value = 0.0;
  while (row >> value) values.push_back(value);
  return values;
}

// 4x4 homogeneous matrices built by hand, independent of the library's kinematics.
using Mat4 = std::array<std::array<double, 4>, 4>;

Mat4 Identity() {
  Mat4 m{};
  for (int i = 0; i < 4; ++i) m[i][i] = 1.0;
  return m;
}

Mat4 Multiply(const Mat4& a, const Mat4& b) {
  Mat4 c{};
  for (int i = 0; i < 4; ++i) {
    for (int j = 0; j < 4; ++j) {
      for (int k = 0; k < 4; ++k) c[i][j] += a[i][k] * b[k][j];
    }
  }
  return c;
}

Mat4 Translation(double x, double y, double z) {
  Mat4 m = Identity();
  m[0][3] = x;
  m[1][3] = y;
  m[2][3] = z;
  return m;
}

// A right-handed rotation by `degrees` about axis 'X', 'Y' or 'Z'.
Mat4 Rotation(char axis, double degrees) {
  const double r = degrees * M_PI / 180.0;
  const double c = std::cos(r);
  const double s = std::sin(r);
  Mat4 m = Identity();
  const int i = axis == 'X' ? 1 : axis == 'Y' ? 2 : 0;
  const int j = axis == 'X' ? 2 : axis == 'Y' ? 0 : 1;
  m[i][i] = c;
  m[i][j] = -s;
  m[j][i] = s;
  m[j][j] = c;
  return m;
}

struct ChainJoint {
  double offset[3];
  int first_value;  // index of the joint's first channel in a frame line; -1 for an end site
};

// World position of the chain's last point: T(offset + position) R... per joint, rotation
// channels applied in `order` (the order the file lists them).
Eigen::Vector3d ChainEnd(const std::vector<ChainJoint>& chain, const std::vector<double>& values,
                         const std::string& order) {
  Mat4 world = Identity();
  for (std::size_t k = 0; k < chain.size(); ++k) {
    const auto& joint = chain[k];
    double t[3] = {joint.offset[0], joint.offset[1], joint.offset[2]};
    int first_rotation = joint.first_value;
    if (k == 0) {
      for (int a = 0; a < 3; ++a) t[a] += values[static_cast<std::size_t>(a)];
      first_rotation = 3;
    }
    world = Multiply(world, Translation(t[0], t[1], t[2]));
    if (joint.first_value < 0) continue;
    for (int a = 0; a < 3; ++a) {
      world = Multiply(world, Rotation(order[static_cast<std::size_t>(a)],
                                       values[static_cast<std::size_t>(first_rotation + a)]));
    }
  }
  return {world[0][3], world[1][3], world[2][3]};
}

TEST(Bvh, ParsesTheShippedCmuFile) {
  auto skeleton = LoadBvh(ShippedPath("01_01.bvh"));
  ASSERT_TRUE(skeleton) << skeleton.error().message;
  EXPECT_EQ(skeleton->JointCount(), 31);
  EXPECT_EQ(static_cast<int>(skeleton->joints.size()), 31 + 7);  // plus seven end sites
  EXPECT_EQ(skeleton->ChannelCount(), 6 + 30 * 3);
  EXPECT_EQ(skeleton->frame_count, 2752);
  EXPECT_NEAR(skeleton->frame_time_s, 0.0083333, kFrameTimeTolerance);
  EXPECT_EQ(skeleton->joints.front().name, "Hips");
  EXPECT_EQ(skeleton->joints[static_cast<std::size_t>(skeleton->FindJoint("LeftForeArm"))].channels,
            (std::vector<BvhChannel>{BvhChannel::kZrotation, BvhChannel::kYrotation,
                                     BvhChannel::kXrotation}));
}

TEST(Bvh, ParsesTheShippedBoxingFileWithItsExtraFrameLine) {
  auto skeleton = LoadBvh(ShippedPath("Boxing_Toes.bvh"));
  ASSERT_TRUE(skeleton) << skeleton.error().message;
  EXPECT_EQ(skeleton->JointCount(), 21);
  EXPECT_EQ(skeleton->frame_count, 3069);
  EXPECT_NEAR(skeleton->frame_time_s, 0.01, kFrameTimeTolerance);
  // Channels in Z X Y order, as the file declares them.
  EXPECT_EQ(skeleton->joints.front().channels,
            (std::vector<BvhChannel>{BvhChannel::kXposition, BvhChannel::kYposition,
                                     BvhChannel::kZposition, BvhChannel::kZrotation,
                                     BvhChannel::kXrotation, BvhChannel::kYrotation}));
}

TEST(Bvh, LeftToeMatchesIndependentForwardKinematicsInTheCmuFile) {
  const std::string path = ShippedPath("01_01.bvh");
  auto skeleton = LoadBvh(path);
  ASSERT_TRUE(skeleton) << skeleton.error().message;
  constexpr int kFrame = 700;
  // Hips -> LHipJoint -> LeftUpLeg -> LeftLeg -> LeftFoot -> LeftToeBase -> End Site, with the
  // offsets as written in the file; every joint has Z Y X rotation channels.
  const std::vector<ChainJoint> chain = {{{0.0, 0.0, 0.0}, 0},
                                         {{0.0, 0.0, 0.0}, 6},
                                         {{1.36306, -1.79463, 0.83929}, 9},
                                         {{2.44811, -6.72613, 0.0}, 12},
                                         {{2.56220, -7.03959, 0.0}, 15},
                                         {{0.15764, -0.43311, 2.32255}, 18},
                                         {{0.0, -0.0, 1.18966}, -1}};
  const auto raw = RawFrameValues(path, kFrame);
  ASSERT_EQ(static_cast<int>(raw.size()), skeleton->ChannelCount());
  const Eigen::Vector3d expected = ChainEnd(chain, raw, "ZYX");

  const int toe = skeleton->FindJoint("LeftToeBase/End Site");
  ASSERT_GE(toe, 0);
  const auto world = ForwardKinematics(*skeleton, FramePose(*skeleton, kFrame));
  const Eigen::Vector3d actual = world[static_cast<std::size_t>(toe)].translation();
  EXPECT_NEAR((actual - expected).norm(), 0.0, kFkToleranceUnits)
      << "library " << actual.transpose() << " vs independent " << expected.transpose();
}

TEST(Bvh, LeftHandMatchesIndependentForwardKinematicsWithZxyChannels) {
  const std::string path = ShippedPath("Boxing_Toes.bvh");
  auto skeleton = LoadBvh(path);
  ASSERT_TRUE(skeleton) << skeleton.error().message;
  constexpr int kFrame = 1234;
  // Hips -> Ab -> Chest -> LeftCollar -> LeftShoulder -> LeftElbow -> LeftWrist -> End Site.
  const std::vector<ChainJoint> chain = {{{0.0, 0.0, 0.0}, 0},       {{0.0, 8.2683, 0.0}, 6},
                                         {{0.0, 22.417377, 0.0}, 9}, {{0.0, 22.417377, 0.0}, 18},
                                         {{20.0, 0.0, 0.0}, 21},     {{25.590265, 0.0, 0.0}, 24},
                                         {{23.45179, 0.0, 0.0}, 27}, {{15.000001, 0.0, 0.0}, -1}};
  const auto raw = RawFrameValues(path, kFrame);
  ASSERT_EQ(static_cast<int>(raw.size()), skeleton->ChannelCount());
  const Eigen::Vector3d expected = ChainEnd(chain, raw, "ZXY");
  const int hand = skeleton->FindJoint("LeftWrist/End Site");
  ASSERT_GE(hand, 0);
  const auto world = ForwardKinematics(*skeleton, FramePose(*skeleton, kFrame));
  EXPECT_NEAR((world[static_cast<std::size_t>(hand)].translation() - expected).norm(), 0.0,
              kFkToleranceUnits);
}

TEST(Bvh, ResamplingHitsStoredFramesAndInterpolatesBetweenThem) {
  auto skeleton = LoadBvh(ShippedPath("Boxing_Toes.bvh"));
  ASSERT_TRUE(skeleton) << skeleton.error().message;
  // At 20 frames/s every output frame is every fifth stored frame (100 frames/s).
  const auto poses = ResampleMotion(*skeleton, 20.0, 4, 1.0);
  ASSERT_EQ(poses.size(), 4U);
  const auto stored = FramePose(*skeleton, 100 + 5 * 3);
  for (std::size_t j = 0; j < stored.rotations.size(); ++j) {
    EXPECT_LT(poses[3].rotations[j].angularDistance(stored.rotations[j]), 1e-6);
    EXPECT_LT((poses[3].translations[j] - stored.translations[j]).norm(), 1e-6);
  }
  // Halfway between two frames the root lies halfway between theirs.
  const auto half = SamplePose(*skeleton, 0.015);
  const auto a = FramePose(*skeleton, 1);
  const auto b = FramePose(*skeleton, 2);
  EXPECT_LT((half.translations[0] - 0.5 * (a.translations[0] + b.translations[0])).norm(), 1e-9);
  // Times past the end clamp to the last frame.
  const auto last = SamplePose(*skeleton, 1e6);
  const auto final_frame = FramePose(*skeleton, skeleton->frame_count - 1);
  EXPECT_LT((last.translations[0] - final_frame.translations[0]).norm(), 1e-12);
}

// A small valid file; tests break it in one place at a time.
constexpr const char* kTinyBvh =
    "HIERARCHY\n"                                                                 // 1
    "ROOT Hips\n"                                                                 // 2
    "{\n"                                                                         // 3
    "  OFFSET 0 0 0\n"                                                            // 4
    "  CHANNELS 6 Xposition Yposition Zposition Zrotation Xrotation Yrotation\n"  // 5
    "  JOINT Knee\n"                                                              // 6
    "  {\n"                                                                       // 7
    "    OFFSET 0 -1 0\n"                                                         // 8
    "    CHANNELS 1 Xrotation\n"                                                  // 9
    "    End Site\n"                                                              // 10
    "    {\n"                                                                     // 11
    "      OFFSET 0 -1 0\n"                                                       // 12
    "    }\n"                                                                     // 13
    "  }\n"                                                                       // 14
    "}\n"                                                                         // 15
    "MOTION\n"                                                                    // 16
    "Frames: 2\n"                                                                 // 17
    "Frame Time: 0.5\n"                                                           // 18
    "0 1 0 0 0 0 90\n"                                                            // 19
    "1 1 0 0 0 0 45\n";                                                           // 20

std::string Replace(std::string text, const std::string& from, const std::string& to) {
  const auto at = text.find(from);
  EXPECT_NE(at, std::string::npos) << from;
  if (at != std::string::npos) text.replace(at, from.size(), to);
  return text;
}

TEST(Bvh, ParsesAMinimalFileWithOneChannel) {
  auto skeleton = ParseBvh(kTinyBvh, "tiny.bvh");
  ASSERT_TRUE(skeleton) << skeleton.error().message;
  EXPECT_EQ(skeleton->ChannelCount(), 7);
  const auto world = ForwardKinematics(*skeleton, FramePose(*skeleton, 0));
  // The knee bends 90 degrees about x: the shin, pointing down (-y), turns to -z.
  EXPECT_NEAR((world[2].translation() - Eigen::Vector3d(0.0, 0.0, -1.0)).norm(), 0.0, 1e-12);
}

void ExpectCorrupt(const std::string& text, const std::string& where, const std::string& what) {
  auto parsed = ParseBvh(text, "walk.bvh");
  ASSERT_FALSE(parsed) << "expected a failure mentioning " << what;
  EXPECT_EQ(parsed.error().code, ErrorCode::kCorruptData);
  EXPECT_NE(parsed.error().message.find(where), std::string::npos) << parsed.error().message;
  EXPECT_NE(parsed.error().message.find(what), std::string::npos) << parsed.error().message;
}

TEST(Bvh, MalformedFilesNameTheFileTheLineAndTheProblem) {
  ExpectCorrupt(Replace(kTinyBvh, "Xrotation\n    End", "Wrotation\n    End"),
                "walk.bvh:9:", "Wrotation");
  ExpectCorrupt(Replace(kTinyBvh, "OFFSET 0 -1 0\n    CHANNELS", "OFFSET 0 x 0\n    CHANNELS"),
                "walk.bvh:8:", "expected a number");
  ExpectCorrupt(Replace(kTinyBvh, "  {\n    OFFSET", "    OFFSET"), "walk.bvh:7:", "'{'");
  ExpectCorrupt(Replace(kTinyBvh, "Frames: 2", "Frames: -2"), "walk.bvh:17:", "frame count");
  ExpectCorrupt(Replace(kTinyBvh, "Frame Time: 0.5", "Frame Time: 0"),
                "walk.bvh:18:", "frame time");
  ExpectCorrupt(Replace(kTinyBvh, "1 1 0 0 0 0 45", "1 1 0 0 0 0"), "walk.bvh:20:", "has 6 values");
  ExpectCorrupt(Replace(kTinyBvh, "1 1 0 0 0 0 45", "1 1 0 nan 0 0 45"),
                "walk.bvh:20:", "not a finite number");
  ExpectCorrupt(Replace(kTinyBvh, "MOTION", "MOTON"), "walk.bvh:16:", "'MOTION'");
}

TEST(Bvh, TruncatedFilesSayTheyAreTruncated) {
  const std::string text = kTinyBvh;
  // Cut inside the hierarchy, inside the last frame line, and after the first frame line.
  ExpectCorrupt(text.substr(0, text.find("  }\n}")), "walk.bvh:", "truncated");
  ExpectCorrupt(text.substr(0, text.size() - 6), "walk.bvh:20:", "truncated");
  ExpectCorrupt(text.substr(0, text.find("1 1 0 0 0 0 45")), "walk.bvh:", "1 of 2 frames");
}

TEST(Bvh, ATruncatedShippedFileNamesItsLastLine) {
  auto text = ReadFileToString(ShippedPath("01_01.bvh"));
  ASSERT_TRUE(text);
  // Keep the hierarchy and 100 frames plus part of the 101st: the MOTION data starts at line 188.
  std::size_t cut = 0;
  for (int line = 0; line < 187 + 100; ++line) cut = text->find('\n', cut) + 1;
  auto parsed = ParseBvh(text->substr(0, cut + 40), "01_01.bvh");
  ASSERT_FALSE(parsed);
  EXPECT_NE(parsed.error().message.find("01_01.bvh:288:"), std::string::npos)
      << parsed.error().message;
  EXPECT_NE(parsed.error().message.find("truncated"), std::string::npos);
}

TEST(Bvh, AMissingFileIsNotFoundAndNamed) {
  testing::TempDir dir;
  auto parsed = LoadBvh(dir / "nowhere.bvh");
  ASSERT_FALSE(parsed);
  EXPECT_EQ(parsed.error().code, ErrorCode::kNotFound);
  EXPECT_NE(parsed.error().message.find("nowhere.bvh"), std::string::npos);
}

}  // namespace
}  // namespace swan::studio
