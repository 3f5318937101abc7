// The export stage as the pipeline runs it: a format that fails leaves the others committed,
// and its error diagnostic is what makes the run fail (core/pipeline/stage.h,
// error_diagnostics_fail_run).
#include "core/export/export_stage.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <filesystem>

#include "core/export/export.h"
#include "core/model/safe_show.h"
#include "tests/core/export/export_test_show.h"
#include "tests/support/temp_dir.h"

namespace swan::export_ {
namespace {

namespace fs = std::filesystem;

Expected<pipeline::StageOutcome> RunExportStage(const SafeShow& safe, const fs::path& dir) {
  if (auto ok = SaveSafeShow(safe, dir / "safety"); !ok) return tl::unexpected(ok.error());
  fs::create_directories(dir / "out");
  const pipeline::StageDefinition stage = ExportStageDefinition();
  pipeline::StageContext ctx;
  ctx.inputs = {pipeline::StageInput{"safety", dir / "safety", "hash"}};
  ctx.params = ExportParamTable().ToJson(ExportParams{});
  ctx.output_dir = dir / "out";
  ctx.project_dir = dir;
  NullLogSink log;
  ctx.log = &log;
  return stage.FindBackend(stage.default_backend)->run(ctx);
}

TEST(ExportStageTest, AFailedFormatIsAnErrorDiagnosticOfAnArtifactHoldingTheOthers) {
  EXPECT_TRUE(ExportStageDefinition().error_diagnostics_fail_run);
  swan::testing::TempDir dir;
  // Drone 1's light programme does not fit the Crazyflie's light memory.
  const SafeShow safe =
      testing::MakeTestSafeShow({.drones = 2, .duration_s = 60.0, .flickering_drones = {1}});
  auto outcome = RunExportStage(safe, dir.Path());
  ASSERT_TRUE(outcome) << outcome.error().message;
  int errors = 0;
  for (const Diagnostic& d : outcome->diagnostics) {
    if (d.severity != Severity::kError) continue;
    ++errors;
    EXPECT_EQ(d.code, "export.format-failed");
    EXPECT_EQ(d.message.rfind("crazyflie export not written", 0), 0u) << d.message;
  }
  EXPECT_EQ(errors, 1);
  const bool partial = std::any_of(
      outcome->diagnostics.begin(), outcome->diagnostics.end(), [](const Diagnostic& d) {
        return d.code == "export.partial" &&
               d.message.rfind(
                   "written and verified: crazyswarm2, skyc, csv; not written: "
                   "crazyflie",
                   0) == 0;
      });
  EXPECT_TRUE(partial);
  EXPECT_FALSE(fs::exists(dir.Path() / "out" / "crazyflie"));
  EXPECT_TRUE(fs::exists(dir.Path() / "out" / "skyc" / "show.skyc"));
  EXPECT_TRUE(fs::exists(dir.Path() / "out" / "export.json"));
}

TEST(ExportStageTest, AShowThatEveryFormatPassesHasNoErrorDiagnostic) {
  swan::testing::TempDir dir;
  auto outcome = RunExportStage(testing::MakeTestSafeShow({.drones = 2}), dir.Path());
  ASSERT_TRUE(outcome) << outcome.error().message;
  for (const Diagnostic& d : outcome->diagnostics) {
    EXPECT_NE(d.severity, Severity::kError) << d.ToString();
  }
  EXPECT_TRUE(fs::exists(dir.Path() / "out" / "crazyflie" / "manifest.json"));
}

}  // namespace
}  // namespace swan::export_
