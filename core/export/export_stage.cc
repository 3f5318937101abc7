#include "core/export/export_stage.h"

#include <nlohmann/json.hpp>

#include "core/common/atomic_file.h"
#include "core/export/export.h"
#include "core/model/safe_show.h"

namespace swan::export_ {

pipeline::StageDefinition ExportStageDefinition() {
  pipeline::StageDefinition stage;
  stage.name = "export";
  stage.title = "Export";
  stage.doc = "Crazyflie, Crazyswarm2, Skybrush .skyc and CSV show files";
  stage.inputs = {"safety"};
  stage.params = ExportParamTable().Schema();
  // A format that fails leaves the others written (ExportShow): the artifact is committed with
  // them, and its error diagnostic (export.format-failed) fails the run, exit status 8.
  stage.error_diagnostics_fail_run = true;

  pipeline::StageBackend standard;
  standard.name = "standard";
  standard.doc =
      "Every format, decoded again and verified; the formats that pass are written, a failed "
      "one fails the run";
  standard.version = 2;
  standard.run = [](const pipeline::StageContext& ctx) -> Expected<pipeline::StageOutcome> {
    auto params = ExportParamTable().FromJson(ctx.params);
    if (!params) return tl::unexpected(params.error());
    auto safe = LoadSafeShow(ctx.Input("safety").dir, ctx.progress.Sub(0.0, 0.05));
    if (!safe) return tl::unexpected(safe.error());
    auto result = ExportShow(*safe, kAllExportFormats, *params, DefaultVerifier(),
                             ctx.progress.Sub(0.05, 0.9));
    if (!result) return tl::unexpected(result.error());
    if (const auto failure = result->Failure(); failure && !result->AnyPassed()) {
      return tl::unexpected(*failure);
    }
    if (auto ok = WriteExport(*result, ctx.output_dir, ctx.progress.Sub(0.9, 1.0)); !ok) {
      return tl::unexpected(ok.error());
    }
    pipeline::StageOutcome outcome;
    outcome.diagnostics = result->diagnostics;
    for (const FormatSummary& f : result->formats) {
      if (!f.passed) continue;  // its export.format-failed error is among result->diagnostics
      outcome.diagnostics.push_back(Diagnostic{
          Severity::kInfo, "export.format", std::nullopt, std::nullopt,
          std::string(ExportFormatName(f.format)) + ": " + std::to_string(f.total_bytes) +
              " bytes, max fit error " + std::to_string(f.max_fit_error_m) + " m, certificate " +
              (f.certificate.passed ? "passed" : "failed")});
    }
    if (const auto failure = result->Failure()) {
      std::string written;
      std::string failed;
      for (const FormatSummary& f : result->formats) {
        std::string& list = f.passed ? written : failed;
        list += (list.empty() ? "" : ", ") + std::string(ExportFormatName(f.format));
      }
      outcome.diagnostics.push_back(
          Diagnostic{Severity::kWarning, "export.partial", std::nullopt, std::nullopt,
                     "written and verified: " + written + "; not written: " + failed +
                         " (each format's status is in export.json)"});
    }
    return outcome;
  };
  stage.backends = {std::move(standard)};
  stage.default_backend = "standard";
  stage.describe = [](const std::filesystem::path& dir) -> Expected<nlohmann::json> {
    auto text = ReadFileToString(dir / "export.json");
    if (!text) return tl::unexpected(text.error());
    auto json = nlohmann::json::parse(*text, nullptr, false);
    if (json.is_discarded()) {
      return MakeError(ErrorCode::kCorruptData,
                       "'" + (dir / "export.json").string() + "' is not valid JSON");
    }
    return json;
  };
  return stage;
}

}  // namespace swan::export_
