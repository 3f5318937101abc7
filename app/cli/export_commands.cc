// `swan export`: the flyable show of a project (or a safe-show artifact folder) in the drone
// formats of core/export/export.h, verified after encoding; and `swan bench export`: sizes, fit
// errors, certificates and timings of the export of a synthetic show. The formats that pass are
// written (with export.json giving every format's status); when one fails, the command then
// exits 8 (kInfeasible) naming the failed format, why and what to change.
#include <chrono>
#include <cstdio>
#include <iostream>
#include <memory>
#include <nlohmann/json.hpp>
#include <optional>
#include <string>
#include <vector>

#include "app/cli/command_set.h"
#include "core/export/export.h"
#include "core/model/safe_show.h"
#include "core/model/vehicle_preset.h"
#include "core/pipeline/pipeline.h"
#include "core/pipeline/project.h"
#include "render/show/synthetic_show.h"

namespace swan::cli {
namespace fs = std::filesystem;
namespace {

struct ExportOptions {
  fs::path input = ".";
  std::vector<std::string> formats;
  fs::path output;
  double max_fit_error_m = export_::ExportParams{}.max_fit_error_m;
  double csv_rate_hz = export_::ExportParams{}.csv_rate_hz;
  int led_tolerance_levels = export_::ExportParams{}.led_tolerance_levels;
};

struct BenchExportOptions {
  int drones = 49;
  double duration_s = 60.0;
  double spacing_m = 1.0;
  std::string preset = "crazyflie-sim";
  std::vector<std::string> formats;
  fs::path output;
  double max_fit_error_m = export_::ExportParams{}.max_fit_error_m;
};

// The safe show: `dir` is a safe-show artifact (show.json) or a project whose safety stage is
// cached.
Expected<SafeShow> LoadInput(const pipeline::StageRegistry& registry, const fs::path& dir) {
  std::error_code ec;
  if (fs::exists(dir / "show.json", ec)) return LoadSafeShow(dir);
  if (!fs::exists(dir / pipeline::kProjectFileName, ec)) {
    return MakeError(ErrorCode::kNotFound,
                     "'" + dir.string() +
                         "' is neither a project folder (no project.json) nor a safe-show "
                         "artifact (no show.json)");
  }
  auto project = pipeline::Project::Open(registry, dir);
  if (!project) return tl::unexpected(project.error());
  for (const auto& report : pipeline::CachedStages(registry, *project)) {
    if (report.stage == "safety" && report.status != pipeline::StageStatus::kUnavailable &&
        !report.dir.empty() && fs::exists(report.dir / "show.json", ec)) {
      return LoadSafeShow(report.dir);
    }
  }
  return MakeError(ErrorCode::kNotFound, "no flyable show in project '" + dir.string() +
                                             "' yet; run `swan run --to safety` first");
}

Expected<std::vector<export_::ExportFormat>> ParseFormats(const std::vector<std::string>& names) {
  std::vector<export_::ExportFormat> formats;
  for (const std::string& name : names) {
    auto f = export_::ParseExportFormat(name);
    if (!f) {
      return MakeError(ErrorCode::kInvalidArgument,
                       "--format " + name + " is unknown; use crazyflie, crazyswarm2, skyc or csv");
    }
    formats.push_back(*f);
  }
  if (formats.empty())
    formats.assign(export_::kAllExportFormats.begin(), export_::kAllExportFormats.end());
  return formats;
}

void PrintSummary(const GlobalOptions& global, const export_::ExportResult& result,
                  nlohmann::json extra) {
  nlohmann::json summary = result.Summary();
  for (auto& [key, value] : extra.items()) summary[key] = value;
  if (global.json) {
    std::cout << summary.dump(2) << "\n";
    return;
  }
  if (global.quiet) return;
  for (const auto& f : result.formats) {
    if (!f.passed) {
      std::printf("%-12s FAILED, not written (see below)\n",
                  std::string(export_::ExportFormatName(f.format)).c_str());
      continue;
    }
    const auto& c = f.certificate;
    std::printf(
        "%-12s %10zu bytes  fit error %.4f m (drone %d, t=%.2f s)  colour error %d  "
        "certificate %s: min envelope distance %.3f, max speed %.3f m/s, max accel %.3f m/s^2\n",
        std::string(export_::ExportFormatName(f.format)).c_str(), f.total_bytes, f.max_fit_error_m,
        f.worst_fit_drone, f.worst_fit_time_s, f.max_colour_error_levels,
        c.passed ? "passed" : "FAILED", c.min_envelope_distance.value, c.max_speed_mps.value,
        c.max_accel_mps2.value);
  }
  for (const auto& d : result.diagnostics) std::fprintf(stderr, "%s\n", d.ToString().c_str());
}

// After the summary is printed: 0, or the failure on stderr (the JSON summary already holds
// it as "error") and its exit status.
int FailureStatus(const std::optional<Error>& failure) {
  if (!failure) return 0;
  std::fprintf(stderr, "swan: error: %s\n", failure->message.c_str());
  return ExitStatusFor(failure->code);
}

int ExportCommand(const pipeline::StageRegistry& registry, const GlobalOptions& global,
                  const ExportOptions& options) {
  auto formats = ParseFormats(options.formats);
  if (!formats) return ReportError(global, formats.error());
  export_::ExportParams params;
  params.max_fit_error_m = options.max_fit_error_m;
  params.csv_rate_hz = options.csv_rate_hz;
  params.led_tolerance_levels = options.led_tolerance_levels;
  auto normalized = export_::ExportParamTable().FromJson(export_::ExportParamTable().ToJson(params),
                                                         "swan export");
  if (!normalized) return ReportError(global, normalized.error());
  auto safe = LoadInput(registry, options.input);
  if (!safe) return ReportError(global, safe.error());
  auto result = export_::ExportShow(*safe, *formats, *normalized, export_::DefaultVerifier());
  if (!result) return ReportError(global, result.error());
  const auto failure = result->Failure();
  if (failure && !result->AnyPassed()) return ReportError(global, *failure);
  const fs::path out = options.output.empty() ? options.input / "exports" : options.output;
  if (auto ok = export_::WriteExport(*result, out); !ok) return ReportError(global, ok.error());
  nlohmann::json extra = {{"output", out.string()}};
  if (failure) {
    extra["error"] = {{"code", ErrorCodeName(failure->code)}, {"message", failure->message}};
  }
  PrintSummary(global, *result, extra);
  if (!global.json && !global.quiet) std::printf("written to %s\n", out.string().c_str());
  return FailureStatus(failure);
}

int BenchExportCommand(const GlobalOptions& global, const BenchExportOptions& options) {
  auto formats = ParseFormats(options.formats);
  if (!formats) return ReportError(global, formats.error());
  if (auto preset = FindVehiclePreset(options.preset); !preset) {
    return ReportError(global, preset.error());
  }
  render::SyntheticShowParams synthetic;
  synthetic.drone_count = options.drones;
  synthetic.duration_s = options.duration_s;
  synthetic.spacing_m = options.spacing_m;
  auto show = render::MakeSyntheticShow(synthetic);
  if (!show) return ReportError(global, show.error());
  SafeShow safe;
  safe.show = std::move(*show);
  safe.show.vehicle_preset = options.preset;
  safe.control_rate_hz = 8.0;
  export_::ExportParams params;
  params.max_fit_error_m = options.max_fit_error_m;
  const auto start = std::chrono::steady_clock::now();
  auto result = export_::ExportShow(safe, *formats, params, export_::DefaultVerifier());
  const double seconds =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  if (!result) return ReportError(global, result.error());
  const auto failure = result->Failure();
  nlohmann::json extra = {{"drones", options.drones},
                          {"duration_s", options.duration_s},
                          {"preset", options.preset},
                          {"export_and_verify_s", seconds}};
  if (failure) {
    extra["error"] = {{"code", ErrorCodeName(failure->code)}, {"message", failure->message}};
  }
  if (!options.output.empty()) {
    const auto write_start = std::chrono::steady_clock::now();
    if (auto ok = export_::WriteExport(*result, options.output); !ok) {
      return ReportError(global, ok.error());
    }
    extra["write_s"] =
        std::chrono::duration<double>(std::chrono::steady_clock::now() - write_start).count();
  }
  PrintSummary(global, *result, extra);
  if (!global.json && !global.quiet) {
    std::printf("%d drones, %.0f s show: export + decode + verify in %.2f s\n", options.drones,
                options.duration_s, seconds);
  }
  return FailureStatus(failure);
}

}  // namespace

void AddExportCommands(CommandSet& set) {
  auto options = std::make_shared<ExportOptions>();
  auto* cmd = set.root->add_subcommand(
      "export",
      "Write the flyable show as Crazyflie, Crazyswarm2, Skybrush .skyc or CSV files, each "
      "decoded again and verified before it is written");
  set.add_global_flags(cmd);
  cmd->add_option("project", options->input, "Project folder, or a safe-show artifact folder")
      ->capture_default_str();
  cmd->add_option("--format", options->formats,
                  "crazyflie, crazyswarm2, skyc or csv (repeatable; default: all)");
  cmd->add_option("-o,--output", options->output, "Output folder (default: <project>/exports)");
  cmd->add_option("--max-fit-error-m", options->max_fit_error_m,
                  "Largest distance between an exported trajectory and the safe path (m)")
      ->capture_default_str();
  cmd->add_option("--csv-rate-hz", options->csv_rate_hz, "Sample rate of the csv format")
      ->capture_default_str();
  cmd->add_option("--led-tolerance", options->led_tolerance_levels,
                  "Largest LED colour error in 8-bit levels")
      ->capture_default_str();
  const pipeline::StageRegistry* registry = set.registry;
  const GlobalOptions* global = set.global;
  set.Handle(cmd,
             [registry, global, options] { return ExportCommand(*registry, *global, *options); });

  auto bench = std::make_shared<BenchExportOptions>();
  auto* bench_cmd = set.bench->add_subcommand(
      "export",
      "Sizes, fit errors, certificates and time of exporting a synthetic show in every format");
  set.add_global_flags(bench_cmd);
  bench_cmd->add_option("--drones", bench->drones, "Number of drones")->capture_default_str();
  bench_cmd->add_option("--duration", bench->duration_s, "Show duration in seconds")
      ->capture_default_str();
  bench_cmd->add_option("--spacing", bench->spacing_m, "Pad and formation pitch in metres")
      ->capture_default_str();
  bench_cmd->add_option("--preset", bench->preset, "Vehicle preset whose limits are verified")
      ->capture_default_str();
  bench_cmd->add_option("--format", bench->formats, "Formats (repeatable; default: all)");
  bench_cmd->add_option("-o,--output", bench->output, "Also write the files here");
  bench_cmd->add_option("--max-fit-error-m", bench->max_fit_error_m, "Fit error bound (m)")
      ->capture_default_str();
  set.Handle(bench_cmd, [global, bench] { return BenchExportCommand(*global, *bench); });
}

}  // namespace swan::cli
