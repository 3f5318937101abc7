#include <gtest/gtest.h>

#include <nlohmann/json.hpp>

#include "core/common/atomic_file.h"
#include "core/common/error.h"
#include "tests/support/cli_runner.h"

namespace swan {
namespace {

TEST(PlanCliTest, BenchPlanOnSyntheticTracksPrintsSubStepTimesAndThePlanSummary) {
  testing::TempDir dir;
  const auto r = testing::Swan(dir, "bench plan --drones 60 --points 50 --frames 30 --json");
  ASSERT_EQ(r.status, 0) << r.err;
  const auto j = nlohmann::json::parse(r.out);
  EXPECT_EQ(j["benchmark"], "plan");
  EXPECT_EQ(j["drones"], 60);
  for (const char* key : {"preprocess_s", "allocate_s", "assemble_s", "total_s"}) {
    EXPECT_GE(j[key].get<double>(), 0.0) << key;
  }
  EXPECT_LE(j["drones_used"].get<int>(), 60);
  EXPECT_EQ(j["drone_deficit"], 0);
  EXPECT_GT(j["show_duration_s"].get<double>(), 0.0);
  EXPECT_TRUE(j.contains("residual_conflicts"));
}

// A small project (320x180, 12 frames) that `bench plan --clip` opens: the clip's video settings
// and the drone count are applied to it, the rest is kept.
void MakeSmallProject(const testing::TempDir& dir) {
  const auto r = testing::Swan(dir,
                               "run -p p --until prompt --video.frames=12 --video.width-px=320 "
                               "--video.height-px=180");
  ASSERT_EQ(r.status, 0) << r.err;
}

TEST(PlanCliTest, BenchPlanOnAStudioClipPlansTheTracksOfTheRealPipelineAndReusesThemNextTime) {
  testing::TempDir dir;
  MakeSmallProject(dir);
  const auto first =
      testing::Swan(dir, "bench plan --clip horse-gallop --drones 40 --project p --json");
  ASSERT_EQ(first.status, 0) << first.err;
  const auto j = nlohmann::json::parse(first.out);
  EXPECT_EQ(j["drones"], 40);
  EXPECT_NE(j["source"].get<std::string>().find("horse-gallop"), std::string::npos);
  for (const char* stage : {"video", "segment", "track", "plan"}) {
    EXPECT_TRUE(j["pipeline_stage_s"].contains(stage)) << stage << ": " << first.out;
  }
  EXPECT_GT(j["segments_kept"].get<int>(), 0);
  EXPECT_GT(j["drones_used"].get<int>(), 0);
  EXPECT_LE(j["drones_used"].get<int>(), 40);
  // The project now films the clip with 40 drones, and a second bench finds every upstream
  // artifact in its cache: the same tracks, the same plan.
  auto project = ReadFileToString(dir / "p/project.json");
  ASSERT_TRUE(project);
  const auto pj = nlohmann::json::parse(*project);
  EXPECT_EQ(pj["project"]["drones"], 40) << *project;
  EXPECT_EQ(pj["stages"]["video"]["params"]["studio_from_prompt"], false) << *project;
  EXPECT_EQ(pj["stages"]["video"]["params"]["width_px"], 320) << *project;
  const auto second =
      testing::Swan(dir, "bench plan --clip horse-gallop --drones 40 --project p --json");
  ASSERT_EQ(second.status, 0) << second.err;
  const auto k = nlohmann::json::parse(second.out);
  EXPECT_EQ(k["source"], j["source"]);
  EXPECT_EQ(k["drones_used"], j["drones_used"]);
  EXPECT_EQ(k["transitions"], j["transitions"]);
  EXPECT_EQ(k["pipeline_stage_s"], j["pipeline_stage_s"]);
}

TEST(PlanCliTest, BenchPlanWithAnUnknownClipNamesTheClipsThereAre) {
  testing::TempDir dir;
  const auto r = testing::Swan(dir, "bench plan --clip unicorn --drones 10 --project p");
  EXPECT_EQ(r.status, ExitStatusFor(ErrorCode::kInvalidArgument)) << r.err;
  EXPECT_NE(r.err.find("unicorn"), std::string::npos) << r.err;
  EXPECT_NE(r.err.find("horse-gallop"), std::string::npos) << r.err;
}

TEST(PlanCliTest, BenchPlanWithAMissingTrackFolderFailsWithNotFound) {
  testing::TempDir dir;
  const auto r = testing::Swan(dir, "bench plan --drones 10 --tracks no-such-folder");
  EXPECT_EQ(r.status, ExitStatusFor(ErrorCode::kNotFound)) << r.err;
  EXPECT_NE(r.err.find("no-such-folder"), std::string::npos) << r.err;
}

}  // namespace
}  // namespace swan
