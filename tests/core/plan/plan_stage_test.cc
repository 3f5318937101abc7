#include "core/plan/plan_stage.h"

#include <gtest/gtest.h>

#include <fstream>
#include <nlohmann/json.hpp>

#include "core/common/atomic_file.h"
#include "core/common/log.h"
#include "core/model/show_plan.h"
#include "core/model/track_set.h"
#include "core/plan/show_planner.h"
#include "core/plan/synthetic_tracks.h"
#include "tests/support/temp_dir.h"

namespace swan::plan {
namespace {

struct StageRun {
  swan::testing::TempDir dir;
  NullLogSink log;
  pipeline::StageContext ctx;
};

void Prepare(StageRun& run, int drones, const nlohmann::json& params, int points = 24) {
  SyntheticTracksOptions o;
  o.points = points;
  o.frames = 30;
  o.width_px = 320;
  o.height_px = 180;
  o.radius_px = 60.0;
  ASSERT_TRUE(SaveTrackSet(MakeSyntheticTracks(o), run.dir / "track"));
  std::filesystem::create_directories(run.dir / "out");
  const auto stage = PlanStageDefinition();
  auto normalized = stage.params.Normalize(params, "test");
  ASSERT_TRUE(normalized) << normalized.error().message;
  run.ctx.inputs = {pipeline::StageInput{"track", run.dir / "track", "x"}};
  run.ctx.params = *normalized;
  run.ctx.project.drones = drones;
  run.ctx.output_dir = run.dir / "out";
  run.ctx.project_dir = run.dir.Path();
  run.ctx.log = &run.log;
}

TEST(PlanStageTest, WritesTheShowPlanCsvAndSummary) {
  const auto stage = PlanStageDefinition();
  ASSERT_TRUE(stage.IsAvailable());
  StageRun run;
  // As many drones as tracked points: the fleet fills at the busiest moment.
  Prepare(run, 24, nlohmann::json::object());
  const auto outcome = stage.FindBackend(stage.default_backend)->run(run.ctx);
  ASSERT_TRUE(outcome) << outcome.error().message;
  ASSERT_FALSE(outcome->retry.has_value()) << outcome->retry->reason;
  const auto plan = LoadShowPlan(run.dir / "out");
  ASSERT_TRUE(plan) << plan.error().message;
  EXPECT_EQ(plan->show.DroneCount(), 24);
  EXPECT_EQ(plan->show.vehicle_preset, "crazyflie-sim");
  EXPECT_FALSE(plan->time_map.empty());
  EXPECT_TRUE(std::filesystem::exists(run.dir / "out" / "csv" / "drone_0000.csv"));
  EXPECT_TRUE(std::filesystem::exists(run.dir / "out" / "csv" / "drone_0023.csv"));
  const auto summary = stage.describe(run.dir / "out");
  ASSERT_TRUE(summary) << summary.error().message;
  EXPECT_GE((*summary)["fleet_at_peak"].get<double>(), kFleetFillMin);
  EXPECT_TRUE(summary->contains("tempo"));
  EXPECT_EQ((*summary)["fleet_drones"], 24);
  EXPECT_EQ((*summary)["drone_deficit"], 0);
  EXPECT_GT((*summary)["show_duration_s"].get<double>(), 0.0);
  EXPECT_TRUE(summary->contains("residual_conflicts"));
}

TEST(PlanStageTest, AShortFleetAsksTheTrackerForKMissFewerPoints) {
  const auto stage = PlanStageDefinition();
  StageRun run;
  Prepare(run, 5, nlohmann::json::object());
  const auto outcome = stage.FindBackend(stage.default_backend)->run(run.ctx);
  ASSERT_TRUE(outcome) << outcome.error().message;
  ASSERT_TRUE(outcome->retry.has_value());
  EXPECT_EQ(outcome->retry->stage, "track");
  EXPECT_EQ(outcome->retry->param, "max_points");
  // Without track_metrics.json the tracker's budget is the project's drone count.
  const int next = outcome->retry->value.get<int>();
  EXPECT_GE(next, 1);
  EXPECT_LT(next, 5);
  EXPECT_NE(outcome->retry->reason.find("K_miss"), std::string::npos) << outcome->retry->reason;
  EXPECT_FALSE(std::filesystem::exists(run.dir / "out" / "show.json"));
}

TEST(PlanStageTest, TheRetryBudgetStartsFromTheTrackersRecordedPointCount) {
  const auto stage = PlanStageDefinition();
  StageRun run;
  Prepare(run, 5, nlohmann::json::object());
  ASSERT_TRUE(WriteFileAtomic(run.dir / "track" / "track_metrics.json",
                              R"({"tracker": {"max_points": 4}})"));
  const auto outcome = stage.FindBackend(stage.default_backend)->run(run.ctx);
  ASSERT_TRUE(outcome) << outcome.error().message;
  ASSERT_TRUE(outcome->retry.has_value());
  EXPECT_LT(outcome->retry->value.get<int>(), 4);
}

TEST(PlanStageTest, SpareDronesAtTheBusiestMomentAskTheTrackerForMorePoints) {
  // 24 tracked points for 80 drones: about 80 / 24 x as many points.
  const auto stage = PlanStageDefinition();
  StageRun run;
  Prepare(run, 80, nlohmann::json::object());
  const auto outcome = stage.FindBackend(stage.default_backend)->run(run.ctx);
  ASSERT_TRUE(outcome) << outcome.error().message;
  ASSERT_TRUE(outcome->retry.has_value());
  EXPECT_EQ(outcome->retry->stage, "track");
  EXPECT_EQ(outcome->retry->param, "max_points");
  // Without track_metrics.json the tracker's budget is the project's drone count.
  EXPECT_GT(outcome->retry->value.get<int>(), 2 * 80);
  EXPECT_LE(outcome->retry->value.get<int>(), 4 * 80);
  EXPECT_NE(outcome->retry->reason.find("busiest moment"), std::string::npos)
      << outcome->retry->reason;
  EXPECT_FALSE(std::filesystem::exists(run.dir / "out" / "show.json"));
}

TEST(PlanStageTest, AFormationTooLargeForTheHallAsksTheTrackerForTheCountThatFits) {
  // 900 points on a disk of 60 px: even at the envelope's least spacing (0.34 m median) about
  // 12 m across; the hall is 7 m.
  const auto stage = PlanStageDefinition();
  StageRun run;
  Prepare(run, 900, {{"vehicle_preset", "crazyflie-indoor"}}, 900);
  const auto outcome = stage.FindBackend(stage.default_backend)->run(run.ctx);
  ASSERT_TRUE(outcome) << outcome.error().message;
  ASSERT_TRUE(outcome->retry.has_value());
  EXPECT_EQ(outcome->retry->stage, "track");
  EXPECT_EQ(outcome->retry->param, "max_points");
  const int next = outcome->retry->value.get<int>();
  EXPECT_GE(next, 1);
  EXPECT_LT(next, 900);
  EXPECT_NE(outcome->retry->reason.find("flight volume"), std::string::npos)
      << outcome->retry->reason;
  EXPECT_FALSE(std::filesystem::exists(run.dir / "out" / "show.json"));
}

TEST(PlanStageTest, AllowExtraDronesPlansTheShortFleetWithMoreDrones) {
  const auto stage = PlanStageDefinition();
  StageRun run;
  Prepare(run, 5, {{"allow_extra_drones", true}, {"csv_rate_hz", 0.0}});
  const auto outcome = stage.FindBackend(stage.default_backend)->run(run.ctx);
  ASSERT_TRUE(outcome) << outcome.error().message;
  const auto plan = LoadShowPlan(run.dir / "out");
  ASSERT_TRUE(plan);
  EXPECT_GT(plan->required_extra_drones, 0);
  EXPECT_EQ(plan->show.DroneCount(), 5 + plan->required_extra_drones);
  EXPECT_FALSE(std::filesystem::exists(run.dir / "out" / "csv"));
}

}  // namespace
}  // namespace swan::plan
