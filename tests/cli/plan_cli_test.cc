#include <gtest/gtest.h>

#include <nlohmann/json.hpp>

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

TEST(PlanCliTest, BenchPlanWithAMissingTrackFolderFailsWithNotFound) {
  testing::TempDir dir;
  const auto r = testing::Swan(dir, "bench plan --drones 10 --tracks no-such-folder");
  EXPECT_EQ(r.status, ExitStatusFor(ErrorCode::kNotFound)) << r.err;
  EXPECT_NE(r.err.find("no-such-folder"), std::string::npos) << r.err;
}

}  // namespace
}  // namespace swan
