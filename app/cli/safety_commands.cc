#include <tbb/global_control.h>

#include <algorithm>
#include <cstdio>
#include <iostream>
#include <memory>
#include <mutex>
#include <nlohmann/json.hpp>
#include <string>
#include <thread>
#include <vector>

#include "app/cli/command_set.h"
#include "core/model/show_plan.h"
#include "core/safety/ipopt_reference.h"
#include "core/safety/safety_filter.h"
#include "core/safety/synthetic_plans.h"

namespace swan::cli {
namespace {

struct BenchSafetyOptions {
  int drones = 500;
  std::string plan_dir;                // empty: synthetic
  std::string scenario = "formation";  // synthetic scenario: formation or crossing
  std::string reference;               // "" or "ipopt"
  int threads = 0;                     // 0: all cores
  int reference_steps = 0;             // drone-steps compared with Ipopt; 0: all
};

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

int RunBenchSafety(const BenchSafetyOptions& options, const GlobalOptions& global) {
  std::unique_ptr<tbb::global_control> limit;
  if (options.threads > 0) {
    limit = std::make_unique<tbb::global_control>(tbb::global_control::max_allowed_parallelism,
                                                  static_cast<std::size_t>(options.threads));
  }
  ShowPlan plan;
  std::string source;
  if (!options.plan_dir.empty()) {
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
  auto result = safety::FilterShow(plan, safety::SafetyParams{}, {}, filter_options);
  if (!result) return ReportError(global, result.error());
  const safety::SafetyStats& s = result->stats;
  const int threads = static_cast<int>(
      tbb::global_control::active_value(tbb::global_control::max_allowed_parallelism));

  nlohmann::json out = {{"benchmark", "safety"},
                        {"source", source},
                        {"cpu_threads", threads},
                        {"hardware_threads", std::thread::hardware_concurrency()},
                        {"stats", s}};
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
  std::printf("  per drone-step: median %.4f ms, p99 %.4f ms, max %.3f ms\n", s.median_ms, s.p99_ms,
              s.max_ms);
  std::printf("  total: %.2f s for %lld drone-steps\n", s.total_s, s.drone_steps);
  std::printf("  solves: %lld early exits, %lld ADMM, %lld relaxed tracking, %lld failures\n",
              s.early_exits, s.converged, s.relaxed, s.failures);
  std::printf("  tracking: RMSE %.4f m, max deviation %.4f m\n", s.rmse_m, s.max_deviation_m);
  std::printf("  waypoints: min envelope distance %.3f, %lld violations\n",
              s.min_waypoint_envelope_distance, s.waypoint_violations);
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
  set.Handle(cmd, [options, global] { return RunBenchSafety(*options, *global); });
}

}  // namespace

void AddSafetyCommands(CommandSet& set) { AddBenchSafety(set); }

}  // namespace swan::cli
