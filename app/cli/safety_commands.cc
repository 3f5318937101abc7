#include <tbb/global_control.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <ctime>
#include <filesystem>
#include <iostream>
#include <memory>
#include <mutex>
#include <nlohmann/json.hpp>
#include <optional>
#include <string>
#include <thread>
#include <vector>

#include "app/cli/clip_project.h"
#include "app/cli/command_set.h"
#include "core/common/atomic_file.h"
#include "core/model/any_show.h"
#include "core/model/safe_show.h"
#include "core/model/safety_certificate.h"
#include "core/model/show_plan.h"
#include "core/model/vehicle_preset.h"
#include "core/pipeline/pipeline.h"
#include "core/pipeline/project.h"
#include "core/safety/ipopt_reference.h"
#include "core/safety/safety_filter.h"
#include "core/safety/synthetic_plans.h"
#include "core/safety/verify/verify.h"
#include "render/show/synthetic_show.h"

namespace swan::cli {
namespace {

struct BenchSafetyOptions {
  int drones = 500;
  std::string plan_dir;                // empty: synthetic
  std::string clip;                    // a named studio clip: its plan from the real pipeline
  std::string project_dir;             // with clip; empty: out/bench/<clip>-<N>d
  std::string scenario = "formation";  // synthetic scenario: formation or crossing
  std::string reference;               // "" or "ipopt"
  int threads = 0;                     // 0: all cores
  int reference_steps = 0;             // drone-steps compared with Ipopt; 0: all
};

std::string PairText(const Extreme& e) {
  if (e.drone < 0) return "no pair measured";
  char buffer[128];
  std::snprintf(buffer, sizeof buffer, "drones %d and %d at t = %.3f s", e.drone, e.other_drone,
                e.time_s);
  return buffer;
}

std::string DroneText(const Extreme& e) {
  if (e.drone < 0) return "no drone";
  char buffer[96];
  std::snprintf(buffer, sizeof buffer, "drone %d at t = %.3f s", e.drone, e.time_s);
  return buffer;
}

// The certificate's checks, worst cases and verdict, one per line.
void PrintCertificateChecks(const SafetyCertificate& cert) {
  const auto& e = cert.min_envelope_distance;
  if (std::isfinite(e.value)) {
    std::printf("  min envelope distance  %8.3f envelope radii  (%s; >= 1 is clear)\n", e.value,
                PairText(e).c_str());
  } else {
    std::printf("  min envelope distance       none  (no two airborne drones came near)\n");
  }
  std::printf("  max speed              %8.3f m/s             (%s; limit %.3f)\n",
              cert.max_speed_mps.value, DroneText(cert.max_speed_mps).c_str(),
              cert.limits.max_speed_mps);
  std::printf("  max acceleration       %8.3f m/s^2           (%s; limit %.3f)\n",
              cert.max_accel_mps2.value, DroneText(cert.max_accel_mps2).c_str(),
              cert.limits.max_accel_mps2);
  std::printf("  min geofence margin    %8.3f m               (%s; >= 0 is inside)\n",
              cert.min_geofence_margin_m.value, DroneText(cert.min_geofence_margin_m).c_str());
  std::printf("  method: %s\n  trajectories: %s\n", cert.method.c_str(),
              cert.trajectories_hash.c_str());
  for (const Diagnostic& d : cert.diagnostics) std::printf("  %s\n", d.ToString().c_str());
  std::printf("  %s\n", cert.passed ? "PASSED" : "FAILED");
}

double Median(std::vector<double> v) {
  if (v.empty()) return 0.0;
  std::sort(v.begin(), v.end());
  return v[v.size() / 2];
}

// The Ipopt comparison over the same drone-steps: times, objectives and feasibility.
struct ReferenceTally {
  std::mutex mutex;
  std::vector<double> ours_ms;
  std::vector<double> ipopt_ms;
  std::vector<double> cost_ratio;  // ours / Ipopt, on steps where both are feasible
  double our_max_violation = 0.0;
  double ipopt_max_violation = 0.0;
  long long ipopt_unsolved = 0;
  std::size_t claimed = 0;  // drone-steps handed to Ipopt so far
};

int RunBenchSafety(const BenchSafetyOptions& options, const GlobalOptions& global,
                   const pipeline::StageRegistry& registry) {
  std::unique_ptr<tbb::global_control> limit;
  if (options.threads > 0) {
    limit = std::make_unique<tbb::global_control>(tbb::global_control::max_allowed_parallelism,
                                                  static_cast<std::size_t>(options.threads));
  }
  ShowPlan plan;
  std::string source;
  safety::SafetyParams params;
  nlohmann::json upstream_s = nlohmann::json::object();
  std::string upstream_text;
  if (!options.clip.empty() && !options.plan_dir.empty()) {
    return ReportError(global,
                       Error{ErrorCode::kInvalidArgument, "give --clip or --plan, not both"});
  }
  if (!options.clip.empty()) {
    // The real pipeline up to the plan (cached in the project folder), then the filter on that
    // plan with the project's safety parameters, timed here.
    auto run = RunBenchClipProject(registry, "safety", options.clip, options.drones,
                                   options.project_dir, "plan", global.quiet);
    if (!run) return ReportError(global, run.error());
    auto planned = run->Report("plan");
    if (!planned) return ReportError(global, planned.error());
    upstream_s = run->StageSecondsJson();
    upstream_text = run->StageSecondsText();
    auto loaded = LoadShowPlan(planned->dir);
    if (!loaded) return ReportError(global, loaded.error());
    plan = std::move(*loaded);
    auto project_params = safety::SafetyParamTable().FromJson(run->project.Stage("safety").params);
    if (!project_params) return ReportError(global, project_params.error());
    params = *project_params;
    source = "clip " + options.clip + " (" + planned->dir.string() + ")";
  } else if (!options.plan_dir.empty()) {
    auto loaded = LoadShowPlan(options.plan_dir);
    if (!loaded) return ReportError(global, loaded.error());
    plan = std::move(*loaded);
    source = options.plan_dir;
  } else if (options.scenario == "crossing") {
    plan = safety::CrossingPlan(options.drones, std::max(3.0, 0.12 * options.drones), 8.0);
    source = "synthetic crossing";
  } else if (options.scenario == "formation") {
    plan = safety::FormationBenchmarkPlan(options.drones);
    source = "synthetic formation";
  } else {
    return ReportError(
        global, Error{ErrorCode::kInvalidArgument,
                      "--scenario must be formation or crossing, not '" + options.scenario + "'"});
  }
  if (!options.reference.empty() && options.reference != "ipopt") {
    return ReportError(global, Error{ErrorCode::kInvalidArgument,
                                     "--reference must be ipopt, not '" + options.reference + "'"});
  }

  ReferenceTally tally;
  safety::FilterOptions filter_options;
  if (options.reference == "ipopt") {
    const auto limit_steps = static_cast<std::size_t>(options.reference_steps);
    filter_options.on_solve = [&tally, limit_steps](const safety::HorizonSolver& solver,
                                                    const safety::DroneProblem& problem,
                                                    const safety::DroneSolution& solution,
                                                    double ms) {
      {
        std::lock_guard<std::mutex> lock(tally.mutex);
        if (limit_steps > 0 && tally.claimed >= limit_steps) return;
        ++tally.claimed;
      }
      auto reference = safety::SolveWithIpopt(solver, problem);
      if (!reference) return;
      const double ours_cost = solver.Cost(problem, solution.free);
      std::lock_guard<std::mutex> lock(tally.mutex);
      tally.ours_ms.push_back(ms);
      tally.ipopt_ms.push_back(reference->time_ms);
      tally.our_max_violation = std::max(tally.our_max_violation, solution.max_violation);
      tally.ipopt_max_violation = std::max(tally.ipopt_max_violation, reference->max_violation);
      if (!reference->solved) ++tally.ipopt_unsolved;
      if (reference->solved && reference->cost > 0.0) {
        tally.cost_ratio.push_back(ours_cost / reference->cost);
      }
    };
  }
  auto result = safety::FilterShow(plan, params, {}, filter_options);
  if (!result) return ReportError(global, result.error());
  const safety::SafetyStats& s = result->stats;
  // The independent verifier's certificate of the filtered show (continuous time, on the
  // polynomials that are exported), as the safety stage writes it.
  auto preset = FindVehiclePreset(plan.show.vehicle_preset);
  if (!preset) return ReportError(global, preset.error());
  safety::VerifyOptions verify;
  verify.method = "continuous time, SafeShow polynomials";
  const auto verify_start = std::chrono::steady_clock::now();
  auto certificate = safety::VerifyShow(result->safe.show, safety::LimitsFor(*preset), verify);
  if (!certificate) return ReportError(global, certificate.error());
  const double verify_s =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - verify_start).count();
  const int threads = static_cast<int>(
      tbb::global_control::active_value(tbb::global_control::max_allowed_parallelism));

  nlohmann::json out = {{"benchmark", "safety"},
                        {"source", source},
                        {"cpu_threads", threads},
                        {"hardware_threads", std::thread::hardware_concurrency()},
                        {"stats", s},
                        {"certificate", *certificate},
                        {"verify_s", verify_s}};
  if (!upstream_s.empty()) out["pipeline_stage_s"] = upstream_s;
  if (options.reference == "ipopt") {
    double ours = 0.0;
    double ipopt = 0.0;
    for (double v : tally.ours_ms) ours += v;
    for (double v : tally.ipopt_ms) ipopt += v;
    out["ipopt"] = {{"drone_steps", tally.ours_ms.size()},
                    {"ours_total_ms", ours},
                    {"ipopt_total_ms", ipopt},
                    {"ours_median_ms", Median(tally.ours_ms)},
                    {"ipopt_median_ms", Median(tally.ipopt_ms)},
                    {"time_ratio_ipopt_over_ours", ours > 0.0 ? ipopt / ours : 0.0},
                    {"median_cost_ratio_ours_over_ipopt", Median(tally.cost_ratio)},
                    {"ours_max_violation", tally.our_max_violation},
                    {"ipopt_max_violation", tally.ipopt_max_violation},
                    {"ipopt_unsolved", tally.ipopt_unsolved}};
  }
  if (global.json) {
    std::cout << out.dump(2) << "\n";
    return 0;
  }
  std::printf("safety: %d drones, %d MPC steps (%s), %d CPU threads\n", s.drones, s.steps,
              source.c_str(), threads);
  if (!upstream_text.empty()) {
    std::printf("  pipeline (cached after the first run): %s\n", upstream_text.c_str());
  }
  std::printf("  per drone-step: median %.4f ms, p99 %.4f ms, max %.3f ms\n", s.median_ms, s.p99_ms,
              s.max_ms);
  std::printf("  total: %.2f s for %lld drone-steps\n", s.total_s, s.drone_steps);
  std::printf(
      "  solves: %lld early exits, %lld ADMM, %lld relaxed tracking (%lld rescued), %lld "
      "failures\n",
      s.early_exits, s.converged, s.relaxed, s.rescued, s.failures);
  std::printf(
      "  tracking: RMSE %.4f m, max deviation %.4f m (drone %d at t = %.3f s), %lld drone-steps "
      "more than %.1f m off\n",
      s.rmse_m, s.max_deviation_m, s.max_deviation_drone, s.max_deviation_time_s,
      s.off_track_drone_steps, safety::kOffTrackM);
  std::printf("  waypoints: min envelope distance %.3f, %lld violations\n",
              s.min_waypoint_envelope_distance, s.waypoint_violations);
  std::printf("  verified in %.1f s:\n", verify_s);
  PrintCertificateChecks(*certificate);
  if (options.reference == "ipopt") {
    const auto& r = out["ipopt"];
    std::printf(
        "  ipopt reference on the same %zu drone-steps: ours %.1f ms, Ipopt %.1f ms in total "
        "(Ipopt / ours = %.1fx); median objective ours / Ipopt %.3f; max violation ours %.4g, "
        "Ipopt %.4g\n",
        tally.ours_ms.size(), r["ours_total_ms"].get<double>(), r["ipopt_total_ms"].get<double>(),
        r["time_ratio_ipopt_over_ours"].get<double>(),
        r["median_cost_ratio_ours_over_ipopt"].get<double>(), tally.our_max_violation,
        tally.ipopt_max_violation);
  }
  return 0;
}

void AddBenchSafety(CommandSet& set) {
  auto options = std::make_shared<BenchSafetyOptions>();
  auto* cmd = set.bench->add_subcommand(
      "safety",
      "Milliseconds per drone and MPC step of the safety filter (target: median 0.1 ms, "
      "2000 drones in 10 min)");
  set.add_global_flags(cmd);
  cmd->add_option("--drones", options->drones, "Number of drones (synthetic plans)")
      ->capture_default_str();
  cmd->add_option("--clip", options->clip,
                  "A named studio clip (swan studio list): filter its plan from the real pipeline");
  cmd->add_option("--project", options->project_dir,
                  "With --clip: the project folder (default out/bench/<clip>-<N>d; upstream "
                  "stages are cached there)");
  cmd->add_option("--plan", options->plan_dir,
                  "A ShowPlan artifact folder instead of a synthetic plan");
  cmd->add_option("--scenario", options->scenario, "Synthetic plan: formation or crossing")
      ->capture_default_str();
  cmd->add_option("--reference", options->reference,
                  "ipopt: also solve every drone-step with Ipopt and compare");
  cmd->add_option("--threads", options->threads, "Worker threads (0: all cores)")
      ->capture_default_str();
  cmd->add_option("--reference-steps", options->reference_steps,
                  "With --reference: compare only the first N drone-steps (0: all)")
      ->capture_default_str();
  GlobalOptions* global = set.global;
  const pipeline::StageRegistry* registry = set.registry;
  set.Handle(cmd,
             [options, global, registry] { return RunBenchSafety(*options, *global, *registry); });
}

namespace fs = std::filesystem;

// ---------------------------------------------------------------------------------------------
// swan verify

struct VerifyCommandOptions {
  fs::path input;                     // project folder, show artifact folder or file
  std::string stage = "auto";         // for projects: auto, plan, safety or both
  std::optional<std::string> preset;  // --preset: the limits to check against
  double rate_hz = safety::VerifyOptions{}.sample_rate_hz;
  std::optional<double> from_s;        // --from
  std::optional<double> to_s;          // --to
  bool include_grounded = false;       // --include-grounded
  std::optional<fs::path> output_dir;  // -o: write safety_certificate.json there
};

// One set of trajectories to verify and where it came from.
struct VerifyTarget {
  Show show;
  std::string kind;    // "show plan", "safe show"
  fs::path source;     // the artifact folder or file
  std::string method;  // written into the certificate
};

Expected<VerifyTarget> LoadShowArtifact(const fs::path& dir) {
  auto any = LoadAnyShow(dir);
  if (!any) return tl::unexpected(any.error());
  VerifyTarget target;
  target.source = dir;
  target.show = std::move(any->show);
  target.kind = std::move(any->kind);
  target.method = any->is_plan
                      ? "continuous time, the planner's reference polynomials (before the filter)"
                      : "continuous time, the safe show's polynomials (the flown trajectories)";
  return target;
}

Expected<std::vector<VerifyTarget>> LoadProjectTargets(const pipeline::StageRegistry& registry,
                                                       const fs::path& dir,
                                                       const std::string& stage) {
  auto project = pipeline::Project::Open(registry, dir);
  if (!project) return tl::unexpected(project.error());
  std::optional<fs::path> plan;
  std::optional<fs::path> safety;
  for (const auto& report : pipeline::CachedStages(registry, *project)) {
    if (report.status == pipeline::StageStatus::kUnavailable) continue;
    if (report.stage == "plan") plan = report.dir;
    if (report.stage == "safety") safety = report.dir;
  }
  std::vector<fs::path> dirs;
  if ((stage == "plan" || stage == "both") && plan) dirs.push_back(*plan);
  if ((stage == "safety" || stage == "both") && safety) dirs.push_back(*safety);
  if (stage == "auto" && (safety || plan)) dirs.push_back(safety ? *safety : *plan);
  if (dirs.empty() || (stage == "both" && dirs.size() < 2)) {
    const std::string wanted = stage == "auto" ? "plan or safety" : stage;
    return MakeError(ErrorCode::kNotFound, "project '" + dir.string() + "' has no cached " +
                                               wanted + " artifact yet; run `swan run --to " +
                                               (stage == "plan" ? "plan" : "safety") + "` first");
  }
  std::vector<VerifyTarget> targets;
  for (const fs::path& artifact : dirs) {
    auto target = LoadShowArtifact(artifact);
    if (!target) return tl::unexpected(target.error());
    targets.push_back(std::move(*target));
  }
  return targets;
}

// The extension point: turns a path into the trajectories to verify. A project folder gives its
// latest cached plan and/or safety artifact (per `stage`), a folder with show.json the ShowPlan
// or SafeShow in it. Exported files (CSV, Crazyflie trajectories, .skyc) are to be added here:
// each becomes a VerifyTarget (polynomials into a Show; dense samples can go through
// safety::VerifySamples instead).
Expected<std::vector<VerifyTarget>> LoadVerifyTargets(const pipeline::StageRegistry& registry,
                                                      const fs::path& path,
                                                      const std::string& stage) {
  std::error_code ec;
  if (fs::is_directory(path, ec)) {
    if (fs::exists(path / kShowArtifactFile, ec)) {
      auto target = LoadShowArtifact(path);
      if (!target) return tl::unexpected(target.error());
      std::vector<VerifyTarget> targets;
      targets.push_back(std::move(*target));
      return targets;
    }
    if (fs::exists(path / pipeline::kProjectFileName, ec)) {
      return LoadProjectTargets(registry, path, stage);
    }
    return MakeError(ErrorCode::kNotFound, "'" + path.string() +
                                               "' is neither a project folder (no project.json) "
                                               "nor a show artifact (no show.json)");
  }
  if (fs::is_regular_file(path, ec)) {
    return MakeError(ErrorCode::kInvalidArgument,
                     "'" + path.string() +
                         "': verifying exported files is not supported yet; pass a project "
                         "folder or a show artifact folder (with show.json)");
  }
  return MakeError(ErrorCode::kNotFound, "'" + path.string() + "': no such file or folder");
}

void PrintCertificate(const VerifyTarget& target, const std::string& preset,
                      const SafetyCertificate& cert) {
  std::printf("%s %s: %d drones, %.2f s, limits of '%s'\n", target.kind.c_str(),
              target.source.string().c_str(), target.show.DroneCount(), target.show.duration_s,
              preset.c_str());
  PrintCertificateChecks(cert);
}

int VerifyCommand(const pipeline::StageRegistry& registry, const GlobalOptions& global,
                  const VerifyCommandOptions& options) {
  if (options.stage != "auto" && options.stage != "plan" && options.stage != "safety" &&
      options.stage != "both") {
    return ReportError(global, Error{ErrorCode::kInvalidArgument,
                                     "--stage '" + options.stage +
                                         "' is unknown; use auto, plan, safety or both"});
  }
  auto targets = LoadVerifyTargets(registry, options.input, options.stage);
  if (!targets) return ReportError(global, targets.error());
  if (options.output_dir && targets->size() != 1) {
    return ReportError(global, Error{ErrorCode::kInvalidArgument,
                                     "-o writes one certificate; use it with --stage plan, "
                                     "safety or auto, not both"});
  }
  bool all_passed = true;
  nlohmann::json results = nlohmann::json::array();
  for (const VerifyTarget& target : *targets) {
    const std::string preset_name = options.preset.value_or(target.show.vehicle_preset);
    auto preset = FindVehiclePreset(preset_name);
    if (!preset) {
      return ReportError(global, Error{ErrorCode::kInvalidParams,
                                       "the limits of vehicle preset '" + preset_name + "' (of " +
                                           target.source.string() + ") are unknown: " +
                                           preset.error().message + "; pass --preset <name>"});
    }
    safety::VerifyOptions verify;
    verify.sample_rate_hz = options.rate_hz;
    if (options.from_s) verify.time_begin_s = *options.from_s;
    if (options.to_s) verify.time_end_s = *options.to_s;
    verify.ignore_grounded = !options.include_grounded;
    verify.method = target.method;
    auto cert = safety::VerifyShow(target.show, safety::LimitsFor(*preset), verify);
    if (!cert) return ReportError(global, cert.error());
    all_passed = all_passed && cert->passed;
    if (options.output_dir) {
      if (auto ok = SaveSafetyCertificate(*cert, *options.output_dir); !ok) {
        return ReportError(global, ok.error());
      }
    }
    if (global.json) {
      nlohmann::json j = *cert;
      j["source"] = target.source.string();
      j["artifact"] = target.kind;
      j["vehicle_preset"] = preset_name;
      results.push_back(std::move(j));
    } else {
      PrintCertificate(target, preset_name, *cert);
    }
  }
  if (global.json) std::cout << (results.size() == 1 ? results[0] : results).dump(2) << "\n";
  if (!all_passed && !global.quiet) {
    std::fprintf(stderr, "swan: the safety certificate failed (see the diagnostics)\n");
  }
  return all_passed ? 0 : ExitStatusFor(ErrorCode::kInfeasible);
}

void AddVerifyCommand(CommandSet& set) {
  auto options = std::make_shared<VerifyCommandOptions>();
  CLI::App* cmd = set.root->add_subcommand(
      "verify",
      "Certify a show: min pairwise envelope distance over continuous time, max speed and "
      "acceleration, geofence margin (exit 0 pass; the infeasible status on fail)");
  set.add_global_flags(cmd);
  cmd->add_option("path", options->input,
                  "A project folder, or a show artifact folder (ShowPlan or SafeShow, with "
                  "show.json)")
      ->required();
  cmd->add_option("--stage", options->stage,
                  "For a project: auto (safety if cached, else plan), plan, safety or both")
      ->capture_default_str();
  cmd->add_option("--preset", options->preset,
                  "Vehicle preset whose limits to check (default: the show's own)");
  cmd->add_option("--rate", options->rate_hz,
                  "Sample intervals per second (motion between them is bounded exactly)")
      ->capture_default_str();
  cmd->add_option("--from", options->from_s, "Start of the checked show time, s (default 0)");
  cmd->add_option("--to", options->to_s, "End of the checked show time, s (default: the end)");
  cmd->add_flag("--include-grounded", options->include_grounded,
                "Also check pairs where a drone is on its pad (phase ground)");
  cmd->add_option("-o,--output", options->output_dir,
                  "Write safety_certificate.json into this folder");
  const pipeline::StageRegistry* registry = set.registry;
  const GlobalOptions* global = set.global;
  set.Handle(cmd,
             [options, registry, global] { return VerifyCommand(*registry, *global, *options); });
}

// ---------------------------------------------------------------------------------------------
// swan bench verify

struct BenchVerifyOptions {
  int drones = 2000;
  double duration_s = 60.0;
  double rate_hz = safety::VerifyOptions{}.sample_rate_hz;
  std::string preset = "crazyflie-sim";
};

int BenchVerifyCommand(const GlobalOptions& global, const BenchVerifyOptions& options) {
  render::SyntheticShowParams params;
  params.drone_count = options.drones;
  params.duration_s = options.duration_s;
  auto show = render::MakeSyntheticShow(params);
  if (!show) return ReportError(global, show.error());
  auto preset = FindVehiclePreset(options.preset);
  if (!preset) return ReportError(global, preset.error());
  safety::VerifyOptions verify;
  verify.sample_rate_hz = options.rate_hz;
  verify.method = "synthetic show (render/show/synthetic_show.h)";
  const auto wall_start = std::chrono::steady_clock::now();
  const std::clock_t cpu_start = std::clock();
  auto cert = safety::VerifyShow(*show, safety::LimitsFor(*preset), verify);
  const double cpu_s = static_cast<double>(std::clock() - cpu_start) / CLOCKS_PER_SEC;
  const double wall_s =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - wall_start).count();
  if (!cert) return ReportError(global, cert.error());
  const int threads = static_cast<int>(
      tbb::global_control::active_value(tbb::global_control::max_allowed_parallelism));
  const double steps = std::ceil(options.duration_s * options.rate_hz);
  const double drone_steps = steps * options.drones;
  if (global.json) {
    std::cout << nlohmann::json{{"benchmark", "verify"},
                                {"drones", options.drones},
                                {"duration_s", options.duration_s},
                                {"sample_rate_hz", options.rate_hz},
                                {"preset", options.preset},
                                {"wall_s", wall_s},
                                {"cpu_s", cpu_s},
                                {"us_per_drone_step", 1e6 * wall_s / drone_steps},
                                {"cpu_threads", threads},
                                {"passed", cert->passed},
                                {"min_envelope_distance", cert->min_envelope_distance.value},
                                {"diagnostics", cert->diagnostics.size()}}
                     .dump(2)
              << "\n";
    return 0;
  }
  std::printf(
      "verify: %d drones, %.1f s synthetic show at %.0f Hz (%.0f steps), limits of '%s', "
      "%d CPU threads\n",
      options.drones, options.duration_s, options.rate_hz, steps, options.preset.c_str(), threads);
  std::printf("  total: %.3f s wall, %.3f s CPU (%.3f us per drone-step, wall)\n", wall_s, cpu_s,
              1e6 * wall_s / drone_steps);
  std::printf(
      "  certificate: %s, min envelope distance %.3f, max speed %.3f m/s, %zu diagnostics\n",
      cert->passed ? "passed" : "failed", cert->min_envelope_distance.value,
      cert->max_speed_mps.value, cert->diagnostics.size());
  return 0;
}

void AddBenchVerifyCommand(CommandSet& set) {
  auto options = std::make_shared<BenchVerifyOptions>();
  CLI::App* cmd = set.bench->add_subcommand(
      "verify", "Time the safety verifier on a synthetic show (default 2000 drones, 60 s, 80 Hz)");
  set.add_global_flags(cmd);
  cmd->add_option("--drones", options->drones, "Number of drones")->capture_default_str();
  cmd->add_option("--duration", options->duration_s, "Show duration, s")->capture_default_str();
  cmd->add_option("--rate", options->rate_hz, "Sample intervals per second")->capture_default_str();
  cmd->add_option("--preset", options->preset, "Vehicle preset whose limits to check")
      ->capture_default_str();
  const GlobalOptions* global = set.global;
  set.Handle(cmd, [options, global] { return BenchVerifyCommand(*global, *options); });
}

}  // namespace

void AddSafetyCommands(CommandSet& set) {
  AddBenchSafety(set);
  AddVerifyCommand(set);
  AddBenchVerifyCommand(set);
}

}  // namespace swan::cli
