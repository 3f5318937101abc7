#include "core/report/report.h"

#include <gtest/gtest.h>

#include "core/simulate/simulate.h"
#include "tests/core/report/report_test_util.h"
#include "tests/core/simulate/test_shows.h"

namespace swan::report {
namespace {

using swan::testing::CircleDrone;
using swan::testing::SelfContained;
using swan::testing::ShowOf;
using swan::testing::TagsBalance;

ReportInputs FullInputs() {
  ReportInputs in;
  in.title = "SWAN show: a <test> & a circle";
  in.safe_show = ShowOf({CircleDrone(Eigen::Vector3d(0.0, 0.0, 0.0), 0.5, 0.5, 6.0),
                         CircleDrone(Eigen::Vector3d(1.0, 0.0, 0.0), 0.5, 0.5, 6.0),
                         CircleDrone(Eigen::Vector3d(2.0, 0.0, 0.0), 0.5, 0.5, 6.0)},
                        6.0);
  for (auto& drone : in.safe_show->show.drones) {
    drone.leds.keyframes = {{0.0, {255, 0, 0}}, {6.0, {0, 0, 255}}};
  }
  auto flown = simulate::SimulateShow(*in.safe_show, simulate::SimulateParams{});
  EXPECT_TRUE(flown);
  in.flight_log = flown->log;
  in.track_metrics = nlohmann::json{{"coverage", 0.93}, {"churn_per_s", 1.5}};
  in.timings = {
      {"track", "adaptive", 1.25}, {"safety", "mpc", 12.5}, {"simulate", "rigid-body", 2.0}};
  in.stills.push_back({"first frame", std::string("\x89PNG\r\n\x1a\n", 8)});
  return in;
}

TEST(ReportTest, TheJsonCarriesEveryRequiredMetric) {
  auto report = BuildReport(FullInputs(), ReportParams{});
  ASSERT_TRUE(report) << report.error().message;
  const nlohmann::json& m = report->metrics;
  for (const char* key : {"mean_reference_speed_mps", "rmse_cm", "lag_adjusted_rmse_cm", "lag_s",
                          "min_distance_flown_cm", "min_distance_reference_cm",
                          "median_nn_distance_flown_cm", "median_nn_distance_reference_cm"}) {
    ASSERT_TRUE(m["figure4d"].contains(key)) << key;
    EXPECT_TRUE(m["figure4d"][key].is_number()) << key;
  }
  for (const char* key : {"normalised_time", "flown", "reference"}) {
    ASSERT_TRUE(m["figure3"][key].is_array()) << key;
    EXPECT_FALSE(m["figure3"][key].empty()) << key;
  }
  EXPECT_TRUE(m["figure3"]["min_normalised_distance_flown"].is_number());
  EXPECT_EQ(m["figure6"]["stages"].size(), 3u);
  EXPECT_DOUBLE_EQ(m["figure6"]["total_s"].get<double>(), 15.75);
  EXPECT_EQ(m["tracking_metrics"]["coverage"].get<double>(), 0.93);
  EXPECT_EQ(m["contacts"]["contact_samples"].get<int>(), 0);
  EXPECT_TRUE(m["simulation"]["command_latency_s"].is_number());
  // The simulated latency shows up as the estimated lag.
  EXPECT_NEAR(m["figure4d"]["lag_s"].get<double>(), 0.3, 0.05);
  EXPECT_LT(m["figure4d"]["lag_adjusted_rmse_cm"].get<double>(), 5.0);
  // No certificate was given: noted, not fatal.
  EXPECT_TRUE(m["safety_certificate"].is_null());
  EXPECT_FALSE(m["notes"].empty());
}

TEST(ReportTest, TheHtmlIsWellFormedAndSelfContained) {
  auto report = BuildReport(FullInputs(), ReportParams{});
  ASSERT_TRUE(report);
  const std::string& html = report->html;
  EXPECT_TRUE(TagsBalance(html));
  EXPECT_TRUE(SelfContained(html));
  EXPECT_NE(html.find("<svg"), std::string::npos);
  EXPECT_NE(html.find("data:image/png;base64,iVBORw0KGgo="), std::string::npos);
  // The title is escaped.
  EXPECT_NE(html.find("a &lt;test&gt; &amp; a circle"), std::string::npos);
  EXPECT_NE(html.find("Figure 4 D"), std::string::npos);
  EXPECT_NE(html.find("Figure 3"), std::string::npos);
  EXPECT_NE(html.find("Figure 6"), std::string::npos);
}

TEST(ReportTest, AReportWithoutAnyInputIsStillWritten) {
  ReportInputs in;
  auto report = BuildReport(in, ReportParams{});
  ASSERT_TRUE(report);
  EXPECT_TRUE(report->metrics["figure4d"].is_null());
  EXPECT_GE(report->metrics["notes"].size(), 3u);
  EXPECT_TRUE(TagsBalance(report->html));
  EXPECT_TRUE(SelfContained(report->html));
}

TEST(ReportTest, ASimulatedCollisionIsAnErrorDiagnostic) {
  ReportInputs in;
  in.safe_show = ShowOf({CircleDrone(Eigen::Vector3d(0.0, 0.0, 0.0), 0.5, 0.5, 5.0),
                         CircleDrone(Eigen::Vector3d(0.05, 0.0, 0.0), 0.5, 0.5, 5.0)},
                        5.0);
  auto flown = simulate::SimulateShow(*in.safe_show, simulate::SimulateParams{});
  ASSERT_TRUE(flown);
  in.flight_log = flown->log;
  auto report = BuildReport(in, ReportParams{});
  ASSERT_TRUE(report);
  EXPECT_GT(report->metrics["contacts"]["contact_pairs"].get<int>(), 0);
  const bool flagged =
      std::any_of(report->diagnostics.begin(), report->diagnostics.end(), [](const Diagnostic& d) {
        return d.code == "report.contact" && d.severity == Severity::kError;
      });
  EXPECT_TRUE(flagged);
  EXPECT_NE(report->html.find("pairs of drones touched"), std::string::npos);
}

TEST(ReportTest, Base64MatchesTheRfcVectors) {
  EXPECT_EQ(Base64(""), "");
  EXPECT_EQ(Base64("f"), "Zg==");
  EXPECT_EQ(Base64("fo"), "Zm8=");
  EXPECT_EQ(Base64("foo"), "Zm9v");
  EXPECT_EQ(Base64("foobar"), "Zm9vYmFy");
}

}  // namespace
}  // namespace swan::report
