#include <gtest/gtest.h>

#include <nlohmann/json.hpp>

#include "core/common/error.h"
#include "tests/support/cli_runner.h"

namespace swan {
namespace {

using testing::Swan;

TEST(SwanTrackCli, EvalTrackPrintsOursAndTheBaselineSideBySide) {
  testing::TempDir dir;
  const auto r = Swan(dir,
                      "eval track --clip horse-gallop --drones 40 --size 160x90 --frames 8 "
                      "--clip-cache clips --json");
  if (r.status == ExitStatusFor(ErrorCode::kUnavailable))
    GTEST_SKIP() << "no GL context: " << r.err;
  ASSERT_EQ(r.status, 0) << r.err;
  const auto j = nlohmann::json::parse(r.out);
  EXPECT_EQ(j["clip"], "horse-gallop");
  EXPECT_EQ(j["frames"], 8);
  for (const char* side : {"adaptive", "persistent"}) {
    const auto& m = j[side];
    for (const char* key :
         {"coverage_mean", "coverage_min", "active_ratio_mean", "churn_per_point_s",
          "uniformity_cv", "drift_median_px", "part_jump_rate"}) {
      EXPECT_TRUE(m.contains(key)) << side << " lacks " << key;
    }
    EXPECT_GT(m["coverage_mean"].get<double>(), 0.0) << side;
  }
  // The baseline never terminates a segment.
  EXPECT_EQ(j["persistent"]["churn_per_point_s"].get<double>(), 0.0);
}

TEST(SwanTrackCli, BenchTrackPrintsTheTimeSplitAndTheFlowSettings) {
  testing::TempDir dir;
  const auto r = Swan(dir,
                      "bench track --clip horse-gallop --drones 40 --size 160x90 --frames 8 "
                      "--clip-cache clips --json");
  if (r.status == ExitStatusFor(ErrorCode::kUnavailable))
    GTEST_SKIP() << "no GL context: " << r.err;
  ASSERT_EQ(r.status, 0) << r.err;
  const auto j = nlohmann::json::parse(r.out);
  EXPECT_EQ(j["benchmark"], "track");
  EXPECT_EQ(j["frames"], 8);
  EXPECT_EQ(j["flow"], "dis");
  EXPECT_EQ(j["dis_preset"], "fine");
  EXPECT_GT(j["segments"].get<int>(), 0);
  const auto& t = j["timings"];
  double parts = 0.0;
  for (const char* key : {"init_s", "flow_s", "forces_s", "culling_s", "insertion_s"}) {
    ASSERT_TRUE(t.contains(key)) << key;
    EXPECT_GE(t[key].get<double>(), 0.0) << key;
    parts += t[key].get<double>();
  }
  // The split is of the total: its parts cannot add up to more.
  EXPECT_LE(parts, t["total_s"].get<double>() * 1.001 + 1e-3);
}

TEST(SwanTrackCli, AnUnknownFlowEstimatorIsAUsageError) {
  testing::TempDir dir;
  const auto r = Swan(dir, "eval track --clip horse-gallop --flow magic --clip-cache clips");
  EXPECT_EQ(r.status, ExitStatusFor(ErrorCode::kInvalidArgument)) << r.err;
  EXPECT_NE(r.err.find("magic"), std::string::npos) << r.err;
}

}  // namespace
}  // namespace swan
