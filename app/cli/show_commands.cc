// `swan eval show DIR`: the tempo and shape figures of a project's show (issue 27): show and
// formation duration against the clip, the tempo bound and ratio, fleet at peak and spacing
// ratio from the flown CSV export at 1 Hz, the certificate, the filter's tracking error, and
// which export formats were written.
#include <Eigen/Core>
#include <algorithm>
#include <charconv>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <iostream>
#include <memory>
#include <nlohmann/json.hpp>
#include <string>
#include <string_view>
#include <vector>

#include "app/cli/command_set.h"
#include "core/common/atomic_file.h"
#include "core/pipeline/pipeline.h"
#include "core/pipeline/project.h"
#include "core/report/show_shape.h"

namespace swan::cli {
namespace {
namespace fs = std::filesystem;

// The figures are defined on 1 Hz samples of the flown trajectories.
constexpr double kSampleRateHz = 1.0;

struct EvalShowOptions {
  std::string project_dir = "out/default";
};

Expected<nlohmann::json> ReadJson(const fs::path& file) {
  auto text = ReadFileToString(file);
  if (!text) return tl::unexpected(text.error());
  auto j = nlohmann::json::parse(*text, nullptr, /*allow_exceptions=*/false);
  if (j.is_discarded()) {
    return MakeError(ErrorCode::kCorruptData, "'" + file.string() + "' is not valid JSON");
  }
  return j;
}

// The rows of csv/drone_NNNN.csv (t,x,y,z,r,g,b) at multiples of 1 / kSampleRateHz.
Expected<std::vector<Eigen::Vector3d>> ReadSamples(const fs::path& file, double rate_hz) {
  auto text = ReadFileToString(file);
  if (!text) return tl::unexpected(text.error());
  const int every = static_cast<int>(std::lround(rate_hz / kSampleRateHz));
  if (every < 1 || std::abs(every * kSampleRateHz - rate_hz) > 1e-9) {
    return MakeError(ErrorCode::kInvalidArgument,
                     "the csv export's rate " + std::to_string(rate_hz) +
                         " Hz is not a whole multiple of 1 Hz; export with "
                         "--export.csv-rate-hz=10");
  }
  std::vector<Eigen::Vector3d> out;
  std::string_view rest(*text);
  int row = -1;  // the header is row -1
  while (!rest.empty()) {
    const auto end = rest.find('\n');
    const std::string_view line = rest.substr(0, end);
    rest = end == std::string_view::npos ? std::string_view() : rest.substr(end + 1);
    if (row >= 0 && row % every == 0 && !line.empty()) {
      double v[4];
      const char* p = line.data();
      const char* stop = line.data() + line.size();
      for (double& x : v) {
        auto [next, ec] = std::from_chars(p, stop, x);
        if (ec != std::errc()) {
          return MakeError(
              ErrorCode::kCorruptData,
              "'" + file.string() + "' row " + std::to_string(row + 2) + " is not t,x,y,z,r,g,b");
        }
        p = next < stop ? next + 1 : next;
      }
      out.emplace_back(v[1], v[2], v[3]);
    }
    ++row;
  }
  return out;
}

int EvalShow(const GlobalOptions& global, const pipeline::StageRegistry& registry,
             const EvalShowOptions& options) {
  auto project = pipeline::Project::Open(registry, options.project_dir);
  if (!project) return ReportError(global, project.error());
  fs::path plan_dir;
  fs::path safety_dir;
  fs::path export_dir;
  for (const auto& report : pipeline::CachedStages(registry, *project)) {
    if (report.stage == "plan") plan_dir = report.dir;
    if (report.stage == "safety") safety_dir = report.dir;
    if (report.stage == "export") export_dir = report.dir;
  }
  if (plan_dir.empty()) {
    return ReportError(global, Error{ErrorCode::kNotFound,
                                     "no planned show in '" + options.project_dir +
                                         "'; run `swan run -p " + options.project_dir + "`"});
  }
  nlohmann::json out = {{"project", options.project_dir}};
  auto plan = ReadJson(plan_dir / "plan_summary.json");
  if (!plan) return ReportError(global, plan.error());
  plan->erase("diagnostics");
  out["plan"] = *plan;
  out["formation_over_clip"] =
      plan->value("clip_duration_s", 0.0) > 0.0
          ? plan->value("formation_duration_s", 0.0) / plan->value("clip_duration_s", 1.0)
          : 0.0;
  if (!safety_dir.empty()) {
    auto cert = ReadJson(safety_dir / "safety_certificate.json");
    if (!cert) return ReportError(global, cert.error());
    auto stats = ReadJson(safety_dir / "safety_stats.json");
    if (!stats) return ReportError(global, stats.error());
    out["certificate_passed"] = cert->value("passed", false);
    out["min_envelope_distance"] = (*cert)["min_envelope_distance"];
    out["filter"] = {{"rmse_m", stats->value("rmse_m", 0.0)},
                     {"max_deviation_m", stats->value("max_deviation_m", 0.0)},
                     {"failures", stats->value("failures", 0)}};
  }
  if (!export_dir.empty()) {
    auto summary = ReadJson(export_dir / "export.json");
    if (!summary) return ReportError(global, summary.error());
    out["export"] = *summary;
    const fs::path csv = export_dir / "csv";
    auto manifest = ReadJson(csv / "manifest.json");
    if (manifest) {
      const double rate = manifest->value("rate_hz", 10.0);
      std::vector<fs::path> files;
      std::error_code ec;
      for (const auto& entry : fs::directory_iterator(csv, ec)) {
        if (entry.path().extension() == ".csv") files.push_back(entry.path());
      }
      std::sort(files.begin(), files.end());
      std::vector<std::vector<Eigen::Vector3d>> per_drone;
      for (const auto& f : files) {
        auto samples = ReadSamples(f, rate);
        if (!samples) return ReportError(global, samples.error());
        per_drone.push_back(std::move(*samples));
      }
      std::size_t count = per_drone.empty() ? 0 : per_drone.front().size();
      for (const auto& d : per_drone) count = std::min(count, d.size());
      std::vector<Eigen::Matrix3Xd> positions(
          count, Eigen::Matrix3Xd(3, static_cast<Eigen::Index>(per_drone.size())));
      for (std::size_t k = 0; k < count; ++k) {
        for (std::size_t d = 0; d < per_drone.size(); ++d) {
          positions[k].col(static_cast<Eigen::Index>(d)) = per_drone[d][k];
        }
      }
      const report::ShowShape shape = report::MeasureShowShape(positions, 1.0 / kSampleRateHz);
      out["shape"] = {{"fleet", shape.fleet},
                      {"peak_time_s", shape.peak_time_s},
                      {"airborne_at_peak", shape.airborne_at_peak},
                      {"fleet_at_peak", shape.fleet_at_peak},
                      {"median_nn_at_peak_m", shape.median_nn_at_peak_m},
                      {"min_distance_m", shape.min_distance_m},
                      {"min_distance_time_s", shape.min_distance_time_s},
                      {"spacing_ratio", shape.spacing_ratio}};
    }
  }
  if (global.json) {
    std::cout << out.dump(2) << "\n";
    return 0;
  }
  const auto& p = out["plan"];
  std::printf(
      "show %.1f s, formation %.1f s for a %.1f s clip (%.1f x), tempo bound %.1f s, "
      "ratio %.2f, tempo set by %s\n",
      p.value("show_duration_s", 0.0), p.value("formation_duration_s", 0.0),
      p.value("clip_duration_s", 0.0), out.value("formation_over_clip", 0.0),
      p["tempo"].value("bound_s", 0.0), p["tempo"].value("ratio", 0.0),
      p["tempo"].value("set_by", std::string()).c_str());
  if (out.contains("shape")) {
    const auto& s = out["shape"];
    std::printf(
        "fleet at peak %d of %d (%.1f %%), spacing ratio %.2f (median %.3f m / closest "
        "%.3f m at t = %.0f s)\n",
        s.value("airborne_at_peak", 0), s.value("fleet", 0), 100.0 * s.value("fleet_at_peak", 0.0),
        s.value("spacing_ratio", 0.0), s.value("median_nn_at_peak_m", 0.0),
        s.value("min_distance_m", 0.0), s.value("min_distance_time_s", 0.0));
  }
  if (out.contains("certificate_passed")) {
    std::printf("certificate %s, filter RMSE %.3f m, max deviation %.3f m, failures %d\n",
                out.value("certificate_passed", false) ? "passed" : "FAILED",
                out["filter"].value("rmse_m", 0.0), out["filter"].value("max_deviation_m", 0.0),
                out["filter"].value("failures", 0));
  }
  return 0;
}

}  // namespace

void AddShowCommands(CommandSet& set) {
  auto options = std::make_shared<EvalShowOptions>();
  CLI::App* cmd = set.eval->add_subcommand(
      "show",
      "Tempo and shape of a project's show: durations, tempo ratio, fleet at peak, "
      "spacing ratio, certificate, filter error, export formats");
  set.add_global_flags(cmd);
  cmd->add_option("project", options->project_dir, "Project folder")->capture_default_str();
  GlobalOptions* global = set.global;
  const pipeline::StageRegistry* registry = set.registry;
  set.Handle(cmd, [options, global, registry] { return EvalShow(*global, *registry, *options); });
}

}  // namespace swan::cli
