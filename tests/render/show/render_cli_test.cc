// `swan render` and `swan bench render` through the real binary: snapshots of the synthetic show
// against tests/data/snapshots (tolerance: tests/support/image_compare.h), the preview video,
// the side-by-side source, and the command-line errors.
#include <gtest/gtest.h>
#include <sys/wait.h>

#include <cstdlib>
#include <nlohmann/json.hpp>
#include <opencv2/core.hpp>
#include <opencv2/imgcodecs.hpp>
#include <string>
#include <utility>
#include <vector>

#include "core/common/atomic_file.h"
#include "core/common/error.h"
#include "core/media/video_reader.h"
#include "core/model/show_plan.h"
#include "core/model/video.h"
#include "tests/data/synthetic_show.h"
#include "tests/support/cli_runner.h"
#include "tests/support/image_compare.h"
#include "tests/support/temp_dir.h"

namespace swan {
namespace {

namespace fs = std::filesystem;

constexpr int kSnapshotSidePx = 256;
// A preview video frame against the still image of the same time: H.264 at CRF 18 keeps the
// mean absolute difference well below this many levels.
constexpr double kVideoFrameMeanTolerance = 4.0;
// A flat grey through H.264 and limited-range YUV comes back within a few levels.
constexpr double kFlatGreyTolerance = 8.0;

using Result = testing::CliResult;
using testing::Swan;

class RenderCli : public ::testing::Test {
 protected:
  void SetUp() override { testing::WriteSyntheticShowPlan(dir_ / "plan"); }

  void ExpectSnapshot(const std::string& name, const std::string& args) {
    const Result r = Swan(dir_, "render plan " + args + " --size 256x256 -o " + name + ".png");
    ASSERT_EQ(r.status, 0) << r.err;
    const cv::Mat image = cv::imread((dir_ / (name + ".png")).string(), cv::IMREAD_COLOR);
    ASSERT_EQ(image.cols, kSnapshotSidePx);
    ASSERT_EQ(image.rows, kSnapshotSidePx);
    EXPECT_TRUE(testing::MatchesSnapshot(image, fs::path(SWAN_SNAPSHOT_DIR) / (name + ".png"),
                                         SWAN_SNAPSHOT_FAILURE_DIR));
  }

  testing::TempDir dir_;
};

TEST_F(RenderCli, AudienceSnapshotMatchesTheReference) {
  ExpectSnapshot("show_audience", "--time 12 --camera audience");
}

TEST_F(RenderCli, TopSnapshotMatchesTheReference) {
  ExpectSnapshot("show_top", "--time 12 --camera top");
}

TEST_F(RenderCli, OrbitSnapshotWithTrailsMatchesTheReference) {
  ExpectSnapshot("show_orbit", "--time 12 --camera orbit --orbit-angle 35 --trails 1.5");
}

TEST_F(RenderCli, AllocationSnapshotMatchesTheReference) {
  ExpectSnapshot("show_allocation", "--time 10 --camera audience --style allocation");
}

TEST_F(RenderCli, ASafeShowArtifactRendersLikeThePlan) {
  testing::WriteSyntheticSafeShow(dir_ / "safe");
  const Result plan = Swan(dir_, "render plan --time 12 --size 96x64 -o plan.png");
  const Result safe = Swan(dir_, "--json render safe --time 12 --size 96x64 -o safe.png");
  ASSERT_EQ(plan.status, 0) << plan.err;
  ASSERT_EQ(safe.status, 0) << safe.err;
  EXPECT_EQ(nlohmann::json::parse(safe.out)["kind"], "safe show");
  const cv::Mat a = cv::imread((dir_ / "plan.png").string());
  const cv::Mat b = cv::imread((dir_ / "safe.png").string());
  EXPECT_EQ(cv::norm(a, b, cv::NORM_INF), 0.0);
}

TEST_F(RenderCli, APreviewVideoHasOneFramePerTickAndMatchesTheStills) {
  const Result r =
      Swan(dir_, "--json render plan --video preview.mp4 --fps 2 --size 128x96 --camera top");
  ASSERT_EQ(r.status, 0) << r.err;
  const auto summary = nlohmann::json::parse(r.out);
  EXPECT_EQ(summary["video"]["frames"], 49);  // 24 s at 2 fps, both ends included
  auto video = media::ReadVideoFile(dir_ / "preview.mp4");
  ASSERT_TRUE(video) << video.error().message;
  EXPECT_EQ(video->FrameCount(), 49);
  EXPECT_EQ(video->Width(), 128);
  EXPECT_EQ(video->Height(), 96);
  const Result still = Swan(dir_, "render plan --time 12 --size 128x96 --camera top -o t12.png");
  ASSERT_EQ(still.status, 0) << still.err;
  const cv::Mat expected = cv::imread((dir_ / "t12.png").string());
  cv::Mat difference;
  cv::absdiff(video->Frame(24), expected, difference);
  const cv::Scalar mean = cv::mean(difference);
  EXPECT_LT((mean[0] + mean[1] + mean[2]) / 3.0, kVideoFrameMeanTolerance);
}

TEST_F(RenderCli, BesideSourcePutsTheFrameSynchronisedSourceOnTheLeft) {
  // A 4 fps source whose frame i is a flat grey of level 20 * i.
  Video source(64, 48, 4.0);
  for (int i = 0; i < 12; ++i) {
    ASSERT_TRUE(source.AppendFrame(cv::Mat(48, 64, CV_8UC3, cv::Scalar::all(20 * i))));
  }
  ASSERT_TRUE(SaveVideo(source, dir_ / "source"));
  const Result r = Swan(dir_,
                        "render plan --video side.mp4 --fps 2 --size 128x96 "
                        "--beside-source --source source");
  ASSERT_EQ(r.status, 0) << r.err;
  auto video = media::ReadVideoFile(dir_ / "side.mp4");
  ASSERT_TRUE(video) << video.error().message;
  EXPECT_EQ(video->Width(), 128 + 128);  // the source scaled to 96 rows is 128 wide
  for (int frame : {0, 3, 5, 30}) {
    const double t = frame / 2.0;
    const int source_frame = std::min(static_cast<int>(t * 4.0), 11);
    const cv::Scalar left = cv::mean(video->Frame(frame)(cv::Rect(16, 16, 96, 64)));
    EXPECT_NEAR(left[0], 20.0 * source_frame, kFlatGreyTolerance) << "preview frame " << frame;
  }
}

TEST_F(RenderCli, BesideSourceFollowsThePlansTimeMap) {
  // A 4 fps source whose frame i is a flat grey of level 20 * i, and a plan whose formation
  // depicts frames 0 .. 11 between show times 4 and 10 s (takeoff before, landing after).
  Video source(64, 48, 4.0);
  for (int i = 0; i < 12; ++i) {
    ASSERT_TRUE(source.AppendFrame(cv::Mat(48, 64, CV_8UC3, cv::Scalar::all(20 * i))));
  }
  ASSERT_TRUE(SaveVideo(source, dir_ / "source"));
  auto plan = LoadShowPlan(dir_ / "plan");
  ASSERT_TRUE(plan) << plan.error().message;
  plan->time_map = {{4.0, 0.0}, {10.0, 11.0}};
  ASSERT_TRUE(SaveShowPlan(*plan, dir_ / "mapped"));
  const Result r = Swan(dir_,
                        "render mapped --video side.mp4 --fps 2 --size 128x96 "
                        "--beside-source --source source");
  ASSERT_EQ(r.status, 0) << r.err;
  auto video = media::ReadVideoFile(dir_ / "side.mp4");
  ASSERT_TRUE(video) << video.error().message;
  // Preview frame k is show time k / 2: the map holds frame 0 until 4 s, is linear to frame 11
  // at 10 s, then holds it.
  for (const auto& [frame, source_frame] :
       std::vector<std::pair<int, int>>{{2, 0}, {8, 0}, {14, 6}, {20, 11}, {40, 11}}) {
    const cv::Scalar left = cv::mean(video->Frame(frame)(cv::Rect(16, 16, 96, 64)));
    EXPECT_NEAR(left[0], 20.0 * source_frame, kFlatGreyTolerance) << "preview frame " << frame;
  }
}

TEST_F(RenderCli, BadSizesCamerasAndMissingOutputsAreClearErrors) {
  const int invalid = ExitStatusFor(ErrorCode::kInvalidArgument);
  Result r = Swan(dir_, "render plan --size 0x0 -o a.png");
  EXPECT_EQ(r.status, invalid);
  EXPECT_NE(r.err.find("zero-size"), std::string::npos) << r.err;
  r = Swan(dir_, "render plan --size 12by7 -o a.png");
  EXPECT_EQ(r.status, invalid);
  EXPECT_NE(r.err.find("12by7"), std::string::npos) << r.err;
  r = Swan(dir_, "render plan --camera sideways -o a.png");
  EXPECT_EQ(r.status, invalid);
  EXPECT_NE(r.err.find("audience, top, orbit"), std::string::npos) << r.err;
  r = Swan(dir_, "render plan --style disco -o a.png");
  EXPECT_EQ(r.status, invalid);
  r = Swan(dir_, "render plan");
  EXPECT_EQ(r.status, invalid);
  EXPECT_NE(r.err.find("--video"), std::string::npos) << r.err;
  r = Swan(dir_, "render plan --time 99 -o a.png");
  EXPECT_EQ(r.status, invalid);
  EXPECT_NE(r.err.find("outside the show"), std::string::npos) << r.err;
  r = Swan(dir_, "render plan -o a.unknownext");
  EXPECT_EQ(r.status, invalid);
  r = Swan(dir_, "render plan --beside-source --video v.mp4");
  EXPECT_EQ(r.status, ExitStatusFor(ErrorCode::kNotFound));
  EXPECT_NE(r.err.find("--source"), std::string::npos) << r.err;
  EXPECT_FALSE(fs::exists(dir_ / "a.png"));
  EXPECT_FALSE(fs::exists(dir_ / "v.mp4"));
}

TEST_F(RenderCli, AFolderWithoutAShowSaysWhatToRun) {
  Result r = Swan(dir_, "render nowhere -o a.png");
  EXPECT_EQ(r.status, ExitStatusFor(ErrorCode::kNotFound));
  EXPECT_NE(r.err.find("nowhere"), std::string::npos) << r.err;
  ASSERT_EQ(Swan(dir_, "project init p").status, 0);
  r = Swan(dir_, "render p -o a.png");
  EXPECT_EQ(r.status, ExitStatusFor(ErrorCode::kNotFound));
  EXPECT_NE(r.err.find("swan run --to plan"), std::string::npos) << r.err;
}

TEST_F(RenderCli, BenchRenderPrintsMillisecondsPerFrameAsJson) {
  const Result r = Swan(dir_,
                        "bench render --drones 200 --size 320x180 --frames 3 --warmup 1 "
                        "--json");
  ASSERT_EQ(r.status, 0) << r.err;
  const auto j = nlohmann::json::parse(r.out);
  EXPECT_EQ(j["benchmark"], "render");
  EXPECT_EQ(j["drones"], 200);
  EXPECT_GT(j["draw_ms"]["median"].get<double>(), 0.0);
  EXPECT_GE(j["draw_and_readback_ms"]["median"].get<double>(), 0.0);
  EXPECT_FALSE(j["renderer"].get<std::string>().empty());
  const Result bad = Swan(dir_, "bench render --size 0x10");
  EXPECT_EQ(bad.status, ExitStatusFor(ErrorCode::kInvalidArgument));
}

}  // namespace
}  // namespace swan
