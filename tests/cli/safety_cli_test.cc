#include <gtest/gtest.h>

#include <nlohmann/json.hpp>

#include "tests/support/cli_runner.h"

namespace swan {
namespace {

TEST(SwanBenchSafety, PrintsTimesFailuresAndTrackingAsJson) {
  testing::TempDir dir;
  const testing::CliResult r =
      testing::Swan(dir, "bench safety --drones 8 --scenario formation --json");
  ASSERT_EQ(r.status, 0) << r.err;
  const auto json = nlohmann::json::parse(r.out);
  EXPECT_EQ(json.at("benchmark"), "safety");
  const auto& stats = json.at("stats");
  EXPECT_EQ(stats.at("drones"), 8);
  EXPECT_GT(stats.at("drone_steps").get<long long>(), 0);
  EXPECT_GT(stats.at("median_ms_per_drone_step").get<double>(), 0.0);
  EXPECT_TRUE(stats.contains("failures"));
  EXPECT_TRUE(stats.contains("rmse_m"));
}

TEST(SwanBenchSafety, ComparesWithIpoptOnTheSameSteps) {
  testing::TempDir dir;
  const testing::CliResult r = testing::Swan(
      dir,
      "bench safety --drones 3 --scenario crossing --reference ipopt --reference-steps 6 --json");
  ASSERT_EQ(r.status, 0) << r.err;
  const auto json = nlohmann::json::parse(r.out);
  const auto& ipopt = json.at("ipopt");
  EXPECT_EQ(ipopt.at("drone_steps").get<long long>(), 6);
  EXPECT_GT(ipopt.at("time_ratio_ipopt_over_ours").get<double>(), 0.0);
}

TEST(SwanBenchSafety, OnAStudioClipFiltersThePlanOfTheRealPipelineAndPrintsTheCertificate) {
  testing::TempDir dir;
  // A small project (320x180, 12 frames); the bench applies the clip and the drone count to it.
  const auto made = testing::Swan(dir,
                                  "run -p p --until prompt --video.frames=12 --video.width-px=320 "
                                  "--video.height-px=180");
  ASSERT_EQ(made.status, 0) << made.err;
  const testing::CliResult r =
      testing::Swan(dir, "bench safety --clip whale-breach --drones 30 --project p --json");
  ASSERT_EQ(r.status, 0) << r.err;
  const auto json = nlohmann::json::parse(r.out);
  EXPECT_NE(json.at("source").get<std::string>().find("whale-breach"), std::string::npos);
  for (const char* stage : {"video", "segment", "track", "plan"}) {
    EXPECT_TRUE(json.at("pipeline_stage_s").contains(stage)) << stage;
  }
  const auto& stats = json.at("stats");
  EXPECT_GT(stats.at("drones").get<int>(), 0);
  EXPECT_LE(stats.at("drones").get<int>(), 30);
  EXPECT_GT(stats.at("drone_steps").get<long long>(), 0);
  const auto& certificate = json.at("certificate");
  EXPECT_EQ(certificate.at("format"), "swan-safety-certificate");
  EXPECT_TRUE(certificate.at("passed").get<bool>()) << certificate.dump(2);
  EXPECT_GE(certificate.at("min_envelope_distance").at("value").get<double>(), 1.0);
}

TEST(SwanBenchSafety, AnUnknownScenarioIsAnInvalidArgument) {
  testing::TempDir dir;
  const testing::CliResult r = testing::Swan(dir, "bench safety --scenario nope");
  EXPECT_NE(r.status, 0);
  EXPECT_NE(r.err.find("--scenario"), std::string::npos) << r.err;
}

}  // namespace
}  // namespace swan
