// `swan eval segment` on a small studio clip: the CLI renders it (GL), segments it and scores it
// against the studio's ground truth. Exits 77-style skips (GTEST_SKIP) without a GL context.
#include <gtest/gtest.h>

#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <nlohmann/json.hpp>

#include "core/common/error.h"
#include "tests/support/cli_runner.h"
#include "tests/support/temp_dir.h"

namespace swan {
namespace {

// A 320x180, 6-frame horse clip is far smaller than the 1280x720 evaluation, so the bound is
// below the 0.92 target.
constexpr double kSmallClipIouBound = 0.85;
constexpr double kExact = 1e-9;
const char* const kClipArgs = "--clip horse-gallop --size 320x180 --frames 6 --cache clips --json";

bool NoGl(const testing::CliResult& r) {
  return r.status == ExitStatusFor(ErrorCode::kUnavailable);
}

TEST(SegmentCliTest, EvalSegmentScoresTheClassicalBackendAgainstGroundTruth) {
  testing::TempDir dir;
  const auto truth = testing::Swan(dir, std::string("eval segment --backend truth ") + kClipArgs);
  if (NoGl(truth)) GTEST_SKIP() << "no GL context: " << truth.err;
  ASSERT_EQ(truth.status, 0) << truth.err;
  const auto t = nlohmann::json::parse(truth.out);
  EXPECT_NEAR(t["mean_iou"].get<double>(), 1.0, kExact);
  EXPECT_NEAR(t["boundary_f"].get<double>(), 1.0, kExact);

  const auto classical =
      testing::Swan(dir, std::string("eval segment --backend classical ") + kClipArgs);
  ASSERT_EQ(classical.status, 0) << classical.err;
  const auto c = nlohmann::json::parse(classical.out);
  EXPECT_EQ(c["clip"], "horse-gallop");
  EXPECT_EQ(c["frames"], 6);
  EXPECT_GE(c["mean_iou"].get<double>(), kSmallClipIouBound);
  EXPECT_LE(c["worst_iou"].get<double>(), c["mean_iou"].get<double>());
  EXPECT_TRUE(c.contains("boundary_f"));
  // One IoU per frame: their mean is the mean, the worst one the worst frame's.
  const auto& frames = c["frame_iou"];
  ASSERT_EQ(frames.size(), 6U);
  ASSERT_EQ(c["frame_boundary_f"].size(), 6U);
  double sum = 0.0;
  for (const auto& v : frames) sum += v.get<double>();
  EXPECT_NEAR(sum / 6.0, c["mean_iou"].get<double>(), kExact);
  EXPECT_NEAR(frames[c["worst_frame"].get<std::size_t>()].get<double>(),
              c["worst_iou"].get<double>(), kExact);
}

TEST(SegmentCliTest, EvalSegmentTakesClassicalParametersAndNamesTheWrongOnes) {
  testing::TempDir dir;
  // Without GrabCut the masks differ from the defaults' (the parameter reached the backend).
  const auto defaults =
      testing::Swan(dir, std::string("eval segment --backend classical ") + kClipArgs);
  if (NoGl(defaults)) GTEST_SKIP() << "no GL context: " << defaults.err;
  ASSERT_EQ(defaults.status, 0) << defaults.err;
  const auto without = testing::Swan(
      dir,
      std::string("eval segment --backend classical --segment.grabcut-iterations=0 ") + kClipArgs);
  ASSERT_EQ(without.status, 0) << without.err;
  EXPECT_NE(nlohmann::json::parse(without.out)["mean_iou"].get<double>(),
            nlohmann::json::parse(defaults.out)["mean_iou"].get<double>());

  const auto out_of_range =
      testing::Swan(dir, std::string("eval segment --segment.motion_weight=20 ") + kClipArgs);
  EXPECT_EQ(out_of_range.status, ExitStatusFor(ErrorCode::kInvalidParams)) << out_of_range.err;
  EXPECT_NE(out_of_range.err.find("segment.motion_weight"), std::string::npos) << out_of_range.err;
  const auto unknown =
      testing::Swan(dir, std::string("eval segment --segment.nope=1 ") + kClipArgs);
  EXPECT_NE(unknown.status, 0);
  EXPECT_NE(unknown.err.find("--segment.nope is not a parameter"), std::string::npos)
      << unknown.err;
  const auto other_group =
      testing::Swan(dir, std::string("eval segment --track.k-miss=3 ") + kClipArgs);
  EXPECT_NE(other_group.status, 0);
  EXPECT_NE(other_group.err.find("only segment.<name> parameters"), std::string::npos)
      << other_group.err;
}

TEST(SegmentCliTest, EvalSegmentFilmsTheClipOnAnotherSetForAStudioSeed) {
  testing::TempDir dir;
  const auto own = testing::Swan(dir, std::string("eval segment --backend truth ") + kClipArgs);
  if (NoGl(own)) GTEST_SKIP() << "no GL context: " << own.err;
  ASSERT_EQ(own.status, 0) << own.err;
  EXPECT_FALSE(nlohmann::json::parse(own.out).contains("studio_seed"));
  const auto other =
      testing::Swan(dir, std::string("eval segment --backend truth --studio-seed 5 ") + kClipArgs);
  ASSERT_EQ(other.status, 0) << other.err;
  const auto o = nlohmann::json::parse(other.out);
  EXPECT_EQ(o["studio_seed"], 5);
  EXPECT_NEAR(o["mean_iou"].get<double>(), 1.0, kExact);
  // Cached apart from the clip's own, and another set: the first frames differ.
  const auto own_frame = dir / "clips/horse-gallop-320x180-6f/video/frames/000000.png";
  const auto other_frame = dir / "clips/horse-gallop-320x180-6f-seed5/video/frames/000000.png";
  ASSERT_TRUE(std::filesystem::is_regular_file(own_frame));
  ASSERT_TRUE(std::filesystem::is_regular_file(other_frame));
  const auto read = [](const std::filesystem::path& path) {
    std::ifstream in(path, std::ios::binary);
    return std::string(std::istreambuf_iterator<char>(in), {});
  };
  EXPECT_NE(read(own_frame), read(other_frame));

  const auto negative =
      testing::Swan(dir, std::string("eval segment --backend truth --studio-seed -1 ") + kClipArgs);
  EXPECT_EQ(negative.status, ExitStatusFor(ErrorCode::kInvalidArgument)) << negative.err;
  EXPECT_NE(negative.err.find("--studio-seed -1 is out of range"), std::string::npos)
      << negative.err;
}

TEST(SegmentCliTest, IsnetWithoutWeightsSaysHowToGetThem) {
  testing::TempDir dir;
  ::setenv("SWAN_MODEL_DIR", (dir / "no-models").c_str(), 1);
  const std::string home = std::getenv("HOME") != nullptr ? std::getenv("HOME") : "";
  ::setenv("HOME", dir.Path().c_str(), 1);
  const auto r = testing::Swan(dir, std::string("eval segment --backend isnet ") + kClipArgs);
  ::unsetenv("SWAN_MODEL_DIR");
  ::setenv("HOME", home.c_str(), 1);
  if (NoGl(r)) GTEST_SKIP() << "no GL context: " << r.err;
  // The clip is scored with the failure recorded, or the command fails; either way it says how
  // to get the weights.
  EXPECT_NE((r.out + r.err).find("get-isnet-weights.sh"), std::string::npos) << r.out << r.err;
}

}  // namespace
}  // namespace swan
