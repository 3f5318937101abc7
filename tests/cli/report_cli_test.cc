#include <gtest/gtest.h>

#include <nlohmann/json.hpp>

#include "tests/support/cli_runner.h"

namespace swan {
namespace {

TEST(ReportCliTest, BenchSimulateWritesASelfContainedReport) {
  testing::TempDir dir;
  const auto run = testing::Swan(dir, "bench simulate --drones 6 --duration 4 --report out");
  ASSERT_EQ(run.status, 0) << run.err;
  const auto html = ReadFileToString(dir / "out/report.html");
  ASSERT_TRUE(html);
  EXPECT_NE(html->find("<svg"), std::string::npos);
  for (const char* bad : {"http:", "https:", "<script"}) {
    EXPECT_EQ(html->find(bad), std::string::npos) << bad;
  }
  const auto metrics = ReadFileToString(dir / "out/metrics.json");
  ASSERT_TRUE(metrics);
  const auto j = nlohmann::json::parse(*metrics);
  EXPECT_TRUE(j["figure4d"]["lag_adjusted_rmse_cm"].is_number());
  EXPECT_EQ(j["figure6"]["stages"][0]["stage"], "simulate");
}

}  // namespace
}  // namespace swan
