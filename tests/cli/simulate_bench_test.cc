#include <gtest/gtest.h>

#include <nlohmann/json.hpp>

#include "tests/support/cli_runner.h"

namespace swan {
namespace {

TEST(SimulateCliTest, BenchSimulatePrintsItsTimingsAsJson) {
  testing::TempDir dir;
  const auto run = testing::Swan(dir, "bench simulate --drones 8 --duration 4 --json");
  ASSERT_EQ(run.status, 0) << run.err;
  const auto out = nlohmann::json::parse(run.out);
  EXPECT_EQ(out["benchmark"], "simulate");
  EXPECT_EQ(out["drones"], 8);
  EXPECT_GT(out["simulate_s"].get<double>(), 0.0);
  EXPECT_TRUE(out["lag_adjusted_rmse_cm"].is_number());
}

TEST(SimulateCliTest, BenchSimulateRejectsAZeroDroneCount) {
  testing::TempDir dir;
  const auto run = testing::Swan(dir, "bench simulate --drones 0");
  EXPECT_NE(run.status, 0);
  EXPECT_FALSE(run.err.empty());
}

}  // namespace
}  // namespace swan
