// Our per-drone ADMM solver (drone_solver.h) against the Ipopt reference (ipopt_reference.h) on
// the same drone-steps of a small crossing swarm: the problems the filter actually solves, with
// neighbours, handed to both solvers through FilterOptions::on_solve.
#include <gtest/gtest.h>
#include <tbb/global_control.h>

#include <algorithm>
#include <cstdio>
#include <mutex>
#include <vector>

#include "core/common/progress.h"
#include "core/safety/ipopt_reference.h"
#include "core/safety/safety_filter.h"
#include "core/safety/synthetic_plans.h"

namespace swan::safety {
namespace {

constexpr int kDrones = 8;
// Drone-steps handed to Ipopt (up to a second each on a loaded machine): the first ones with
// neighbours that ADMM had to solve (early exits are the exact unconstrained minimiser).
constexpr std::size_t kComparedSteps = 8;
// Where both are feasible, our objective against Ipopt's. Not the few per cent one would like: ADMM
// stops at the first iterate that meets every constraint to within its tolerance, after the rho
// schedule has pinned it to its projections, not at a stationary point (there is no dual-residual
// test), and the collision constraints are not convex. Measured on these drone-steps (2026-12-14):
// ours / Ipopt median 1.33, worst 1.89 (over the first 60 constrained drone-steps of all drones:
// 1.06 to 2.2), with Ipopt's optimum feasible to 1e-8 and ours to 0.01. The limits guard against
// regressions until the solver is made to converge to optimality.
constexpr double kMedianCostRatioLimit = 1.6;
constexpr double kWorstCostRatioLimit = 2.5;
// Our largest constraint violation may exceed Ipopt's by at most this (in each constraint's
// units: m, m/s, m/s^2 or envelope-normalised distance): ADMM's stopping tolerance.
constexpr double kViolationTolerance = 0.01;
// Ipopt counts as feasible below this violation.
constexpr double kFeasible = 1e-4;

struct Compared {
  int drone = 0;
  int step = 0;
  int neighbours = 0;
  SolveStatus status = SolveStatus::kNotConverged;
  double ours_cost = 0.0;
  double ours_violation = 0.0;
  double ipopt_cost = 0.0;
  double ipopt_violation = 0.0;
  bool ipopt_solved = false;
};

TEST(SafetyIpoptComparisonTest, OurSolverMatchesIpoptOnTheDroneStepsOfASmallCrossing) {
  // One thread: the drone-steps are solved in a fixed order, so the compared set is fixed.
  tbb::global_control limit(tbb::global_control::max_allowed_parallelism, 1);
  const ShowPlan plan = CrossingPlan(kDrones, 1.5, 5.0);
  std::mutex mutex;
  std::vector<Compared> compared;
  // The filter is cancelled once the compared set is full.
  CancelToken cancel;
  const Progress progress([](double, std::string_view) {}, cancel);
  FilterOptions options;
  options.on_solve = [&](const HorizonSolver& solver, const DroneProblem& problem,
                         const DroneSolution& solution, double /*ms*/) {
    if (problem.neighbours.empty() || solution.status == SolveStatus::kUnconstrained) return;
    // One drone per step (the crossing is symmetric: the drones of a step solve rotated copies of
    // one problem), so the compared steps spread over the approach.
    if (problem.drone != problem.step % kDrones) return;
    {
      const std::lock_guard lock(mutex);
      if (compared.size() >= kComparedSteps) {
        cancel.Cancel();
        return;
      }
    }
    auto reference = SolveWithIpopt(solver, problem);
    ASSERT_TRUE(reference) << reference.error().message;
    Compared c;
    c.drone = problem.drone;
    c.step = problem.step;
    c.neighbours = static_cast<int>(problem.neighbours.size());
    c.status = solution.status;
    c.ours_cost = solver.Cost(problem, solution.free);
    c.ours_violation = solution.max_violation;
    c.ipopt_cost = reference->cost;
    c.ipopt_violation = reference->max_violation;
    c.ipopt_solved = reference->solved;
    const std::lock_guard lock(mutex);
    compared.push_back(c);
  };
  auto result = FilterShow(plan, SafetyParams{}, progress, options);
  ASSERT_FALSE(result) << "the filter was to be cancelled after the compared drone-steps";
  ASSERT_EQ(result.error().code, ErrorCode::kCancelled) << result.error().message;
  ASSERT_EQ(compared.size(), kComparedSteps) << "the crossing has too few constrained drone-steps";

  int both_feasible = 0;
  double worst_ratio = 0.0;
  std::vector<double> ratios;
  for (const Compared& c : compared) {
    SCOPED_TRACE(testing::Message() << "drone " << c.drone << " step " << c.step << " ("
                                    << c.neighbours << " neighbours)");
    EXPECT_LE(c.ours_violation, c.ipopt_violation + kViolationTolerance);
    const bool ours_feasible = c.status == SolveStatus::kConverged;
    const bool ipopt_feasible = c.ipopt_solved && c.ipopt_violation <= kFeasible;
    if (!ours_feasible || !ipopt_feasible) continue;
    ++both_feasible;
    worst_ratio = std::max(worst_ratio, c.ours_cost / c.ipopt_cost);
    ratios.push_back(c.ours_cost / c.ipopt_cost);
    EXPECT_LE(c.ours_cost, c.ipopt_cost * kWorstCostRatioLimit);
  }
  std::sort(ratios.begin(), ratios.end());
  std::printf(
      "both feasible on %d of %zu drone-steps; objective ours / Ipopt: median %.3f, worst %.3f\n",
      both_feasible, compared.size(), ratios.empty() ? 0.0 : ratios[ratios.size() / 2],
      worst_ratio);
  // Most compared steps must be a real comparison of objectives.
  EXPECT_GE(both_feasible, static_cast<int>(kComparedSteps / 2));
  ASSERT_FALSE(ratios.empty());
  EXPECT_LE(ratios[ratios.size() / 2], kMedianCostRatioLimit);
}

}  // namespace
}  // namespace swan::safety
