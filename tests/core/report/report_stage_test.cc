#include "core/report/report_stage.h"

#include <gtest/gtest.h>

#include <fstream>
#include <sstream>

#include "core/common/atomic_file.h"
#include "core/model/safe_show.h"
#include "core/simulate/simulate_stage.h"
#include "tests/core/report/report_test_util.h"
#include "tests/core/simulate/test_shows.h"
#include "tests/support/temp_dir.h"

namespace swan::report {
namespace {

using swan::testing::CircleDrone;
using swan::testing::ShowOf;

std::string ReadText(const std::filesystem::path& file) {
  std::ifstream in(file);
  std::stringstream s;
  s << in.rdbuf();
  return s.str();
}

// Upstream artifact folders for the report stage; only `safety` (and `simulate` once the simulate
// stage has run) hold anything, as when the other stages' engineers have not landed yet.
struct Upstream {
  swan::testing::TempDir root;
  pipeline::StageContext ctx;

  Upstream() {
    for (const char* stage :
         {"prompt", "video", "segment", "track", "plan", "safety", "simulate"}) {
      const auto dir = root / stage;
      std::filesystem::create_directories(dir);
      ctx.inputs.push_back({stage, dir, std::string("hash-") + stage});
    }
    std::filesystem::create_directories(root / "out");
    ctx.output_dir = root / "out";
    ctx.project_dir = root.Path();
  }
};

TEST(ReportStageTest, ThePipelineRunsSimulateThenReportOnASafeShowAlone) {
  Upstream up;
  const SafeShow safe = ShowOf({CircleDrone(Eigen::Vector3d(0.0, 0.0, 0.0), 0.5, 0.5, 5.0),
                                CircleDrone(Eigen::Vector3d(1.0, 0.0, 0.0), 0.5, 0.5, 5.0)},
                               5.0);
  ASSERT_TRUE(SaveSafeShow(safe, up.root / "safety"));
  ASSERT_TRUE(WriteFileAtomic(up.root / "safety" / "manifest.json",
                              std::string(R"({"compute_seconds": 3.5, "backend": "mpc"})")));
  ASSERT_TRUE(WriteFileAtomic(up.root / "track" / "track_metrics.json",
                              std::string(R"({"coverage": 0.9})")));

  // simulate: reads safety, writes the flight log into the simulate input folder.
  const pipeline::StageDefinition simulate = simulate::SimulateStageDefinition();
  ASSERT_TRUE(simulate.IsAvailable());
  pipeline::StageContext sim_ctx;
  sim_ctx.inputs = {up.ctx.inputs[5]};
  sim_ctx.params = simulate.params.Defaults();
  sim_ctx.output_dir = up.root / "simulate";
  auto flown = simulate.FindBackend(simulate.default_backend)->run(sim_ctx);
  ASSERT_TRUE(flown) << flown.error().message;
  ASSERT_TRUE(std::filesystem::exists(up.root / "simulate" / "positions.npy"));

  const pipeline::StageDefinition report = ReportStageDefinition();
  up.ctx.params = report.params.Defaults();
  auto outcome = report.FindBackend(report.default_backend)->run(up.ctx);
  ASSERT_TRUE(outcome) << outcome.error().message;
  const auto metrics = nlohmann::json::parse(ReadText(up.root / "out" / "metrics.json"));
  EXPECT_TRUE(metrics["figure4d"]["lag_adjusted_rmse_cm"].is_number());
  EXPECT_EQ(metrics["figure6"]["stages"][0]["stage"], "safety");
  EXPECT_EQ(metrics["tracking_metrics"]["coverage"], 0.9);
  // The prompt and the certificate are missing: noted.
  EXPECT_FALSE(metrics["notes"].empty());
  const std::string html = ReadText(up.root / "out" / "report.html");
  EXPECT_TRUE(swan::testing::TagsBalance(html));
  EXPECT_TRUE(swan::testing::SelfContained(html));
}

TEST(ReportStageTest, EmptyUpstreamFoldersGiveAReportFullOfNotesNotAFailure) {
  Upstream up;
  const pipeline::StageDefinition report = ReportStageDefinition();
  up.ctx.params = report.params.Defaults();
  auto outcome = report.FindBackend(report.default_backend)->run(up.ctx);
  ASSERT_TRUE(outcome) << outcome.error().message;
  EXPECT_TRUE(std::filesystem::exists(up.root / "out" / "report.html"));
  const auto metrics = nlohmann::json::parse(ReadText(up.root / "out" / "metrics.json"));
  EXPECT_TRUE(metrics["figure4d"].is_null());
  EXPECT_GE(metrics["notes"].size(), 3u);
}

}  // namespace
}  // namespace swan::report
