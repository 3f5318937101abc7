// `swan bench simulate`: the simulator's headline figure (issue 9: 2000 drones for a full show in
// minutes), measured on the synthetic show (render/show/synthetic_show.h). Also times the
// report's flight metrics on the simulated log.
//
//   swan bench simulate [--drones 2000] [--duration 24] [--no-metrics] [--report DIR]
//
// --report DIR also writes the report stage's report.html and metrics.json for the run, with a
// still of the show rendered off-screen (omitted when no GL context can be created).
#include <tbb/global_control.h>

#include <chrono>
#include <cstdio>
#include <iostream>
#include <memory>
#include <nlohmann/json.hpp>
#include <opencv2/imgcodecs.hpp>
#include <optional>

#include "app/cli/command_set.h"
#include "core/common/atomic_file.h"
#include "core/report/flight_metrics.h"
#include "core/report/report.h"
#include "core/simulate/simulate.h"
#include "render/camera.h"
#include "render/gl/gl_context.h"
#include "render/show/show_renderer.h"
#include "render/show/synthetic_show.h"

namespace swan::cli {
namespace {

struct BenchSimulateOptions {
  int drones = 2000;          // [1, 100000]
  double duration_s = 24.0;   // [4, 3600]
  bool skip_metrics = false;  // only time the simulation
  std::string report_dir;     // non-empty: write report.html and metrics.json here
};

// A PNG still of `show` at time t from the audience camera; nullopt without GL.
std::optional<std::string> RenderStill(const Show& show, double t) {
  constexpr int kWidth = 480;
  constexpr int kHeight = 270;
  auto context = render::GlContext::CreateOffscreen();
  if (!context) return std::nullopt;
  auto renderer = render::ShowRenderer::Create(**context);
  if (!renderer) return std::nullopt;
  (*renderer)->SetShow(show);
  const render::Camera camera =
      render::PresetCamera(render::CameraPreset::kAudience, (*renderer)->ShowBox(),
                           static_cast<double>(kWidth) / kHeight);
  auto image = (*renderer)->Render(t, camera, kWidth, kHeight, render::ShowRenderOptions{});
  if (!image) return std::nullopt;
  std::vector<unsigned char> png;
  if (!cv::imencode(".png", *image, png)) return std::nullopt;
  return std::string(png.begin(), png.end());
}

Expected<void> WriteBenchReport(const BenchSimulateOptions& options, const SafeShow& safe,
                                const FlightLog& log, double simulate_s) {
  report::ReportInputs inputs;
  inputs.title =
      "swan bench simulate: synthetic show, " + std::to_string(options.drones) + " drones";
  inputs.safe_show = safe;
  inputs.flight_log = log;
  inputs.timings = {{"simulate", "rigid-body", simulate_s}};
  inputs.notes.push_back(
      "A benchmark show (render/show/synthetic_show.h), not a safety-filtered one: contacts are "
      "expected where its drones cross.");
  if (auto still = RenderStill(safe.show, 0.5 * safe.show.duration_s)) {
    inputs.stills.push_back({"reference show at mid-show (renderer)", *still});
  }
  auto built = report::BuildReport(inputs, report::ReportParams{});
  if (!built) return tl::unexpected(built.error());
  const std::filesystem::path dir(options.report_dir);
  if (auto ok = WriteFileAtomic(dir / "metrics.json", built->metrics.dump(2) + "\n"); !ok) {
    return ok;
  }
  return WriteFileAtomic(dir / "report.html", built->html);
}

int BenchSimulateCommand(const GlobalOptions& global, const BenchSimulateOptions& options) {
  using Clock = std::chrono::steady_clock;
  render::SyntheticShowParams show_params;
  show_params.drone_count = options.drones;
  show_params.duration_s = options.duration_s;
  auto show = render::MakeSyntheticShow(show_params);
  if (!show) return ReportError(global, show.error());
  SafeShow safe;
  safe.show = std::move(*show);
  safe.control_rate_hz = 8.0;
  const simulate::SimulateParams params;

  const auto start = Clock::now();
  auto result = simulate::SimulateShow(safe, params);
  const double simulate_s = std::chrono::duration<double>(Clock::now() - start).count();
  if (!result) return ReportError(global, result.error());

  double metrics_s = 0.0;
  std::optional<report::FlightMetrics> metrics;
  if (!options.skip_metrics) {
    const auto metrics_start = Clock::now();
    auto computed = report::ComputeFlightMetrics(safe.show, result->log);
    metrics_s = std::chrono::duration<double>(Clock::now() - metrics_start).count();
    if (!computed) return ReportError(global, computed.error());
    metrics = *computed;
  }
  if (!options.report_dir.empty()) {
    if (auto ok = WriteBenchReport(options, safe, result->log, simulate_s); !ok) {
      return ReportError(global, ok.error());
    }
  }
  const double simulated_s = result->log.EndTime() - result->log.start_time_s;
  const double drone_steps =
      static_cast<double>(options.drones) * simulated_s * params.physics_rate_hz;
  const double us_per_drone_step = 1e6 * simulate_s / drone_steps;
  const int threads = static_cast<int>(
      tbb::global_control::active_value(tbb::global_control::max_allowed_parallelism));

  if (global.json) {
    nlohmann::json out = {{"benchmark", "simulate"},
                          {"drones", options.drones},
                          {"show_duration_s", options.duration_s},
                          {"simulated_s", simulated_s},
                          {"physics_rate_hz", params.physics_rate_hz},
                          {"simulate_s", simulate_s},
                          {"us_per_drone_step", us_per_drone_step},
                          {"max_tracking_error_m", result->max_tracking_error_m},
                          {"cpu_threads", threads}};
    if (metrics) {
      out["metrics_s"] = metrics_s;
      out["lag_s"] = metrics->lag.lag_s;
      out["lag_adjusted_rmse_cm"] = metrics->lag.adjusted_rmse_m * 100.0;
      out["contact_pairs"] = metrics->contact_pairs;
    }
    std::cout << out.dump(2) << "\n";
    return 0;
  }
  std::printf("simulate: %d drones, %.1f s show (%.1f s simulated) at %d Hz, %d CPU threads\n",
              options.drones, options.duration_s, simulated_s, params.physics_rate_hz, threads);
  std::printf("  simulation: %.2f s (%.3f us per drone-step; largest tracking error %.3f m)\n",
              simulate_s, us_per_drone_step, result->max_tracking_error_m);
  if (metrics) {
    std::printf("  metrics:    %.2f s (lag %.3f s, RMSE_adj %.2f cm, %d contact pairs)\n",
                metrics_s, metrics->lag.lag_s, metrics->lag.adjusted_rmse_m * 100.0,
                metrics->contact_pairs);
  }
  return 0;
}

}  // namespace

void AddSimulateCommands(CommandSet& set) {
  auto options = std::make_shared<BenchSimulateOptions>();
  CLI::App* cmd = set.bench->add_subcommand(
      "simulate",
      "Seconds to fly a synthetic show in the quadrotor simulator (target: 2000 drones, a full "
      "show, in minutes) and to compute its flight metrics");
  set.add_global_flags(cmd);
  cmd->add_option("--drones", options->drones, "Number of drones")
      ->check(CLI::Range(1, 100000))
      ->capture_default_str();
  cmd->add_option("--duration", options->duration_s, "Show duration in seconds")
      ->check(CLI::Range(4.0, 3600.0))
      ->capture_default_str();
  cmd->add_flag("--no-metrics", options->skip_metrics, "Only time the simulation");
  cmd->add_option("--report", options->report_dir,
                  "Also write report.html and metrics.json of the run into this folder");
  GlobalOptions* global = set.global;
  set.Handle(cmd, [global, options] { return BenchSimulateCommand(*global, *options); });
}

}  // namespace swan::cli
