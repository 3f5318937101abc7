// The safety stage's typed function: the distributed MPC safety filter of the paper's
// "Safety Filter" section (eq. 15-17) in the AxSwarm formulation (reference implementation §2),
// run over a whole ShowPlan.
//
// At every MPC step i (rate 8 Hz, the identified model's), every drone solves its own horizon
// problem (drone_solver.h) from its predicted state, tracking its reference Gamma_k from the
// plan, and the show keeps the first predicted position of each (eq. 17). The output is the
// SafeShow: per drone a clamped cubic spline (C^2) through those waypoints, with the plan's
// phases, LEDs and pads.
//
// Jacobi scheme. Every drone avoids its neighbours' predictions from step i - 1 (shifted by one
// step), so the drones of a step are independent: they are solved in parallel with oneTBB and
// the result is bit-identical for any thread count or order. Then a sequential repair pass in
// drone order (Gauss-Seidel) solves again each drone whose solve failed or whose new prediction
// enters a neighbour's new prediction, against the neighbours' new predictions: under pure
// Jacobi updates both drones of a pair can step into the same space (measured on the default
// show: 4 waypoint pairs inside the envelope, min 0.56; with the repair none, min 1.08).
//
// Responsibility: both drones of a close pair avoid each other (as AxSwarm does), rather than
// AMSwarm 2.0's split that gives each pair to one drone. Under Jacobi updates each drone plans
// against the other's previous prediction, which moves between steps; with both avoiding, each
// contributes separation, so the pair stays clear even when one of the two solves fails (it then
// keeps its previous plan, which the other already avoids) or when the other's plan changed.
// The split halves the constraints, but it makes a pair's safety depend on one stale solve.
// Neither gives a guarantee: a failed drone keeps a plan its neighbours avoided one step earlier,
// not the plans they have moved to since, and in dense symmetric conflicts (the 50-drone crossing
// test, disabled) the drones jam until their problems are infeasible (safety_filter_test.cc).
//
// Priorities when constraints conflict: safety (collision, speed, thrust, acceleration, flight
// volume) before tracking. A drone with active neighbours is solved with the tracking tolerance
// (16c) dropped from the constraints (tracking stays in the cost, so it deviates only as far as
// avoidance needs): a "relaxed" step; the references of a conflict usually make the tolerance
// infeasible, and trying it first doubled the time of exactly the slow solves. A drone without
// neighbours whose solve does not converge is solved again relaxed. A drone-step that still
// does not converge is solved once more, relaxed, with the gentle rho schedule (a "rescue",
// drone_solver.h: the fast schedule pins ADMM to its first projections onto the non-convex
// collision sets). If that fails too (a "failure"), the drone keeps its previous plan shifted in
// time, or the solver's last iterate where that violates less (at the first step there is no
// previous plan). All are counted, and failures become diagnostics.
//
// Failure behaviour: kInvalidParams for invalid params or an unknown vehicle preset;
// kInvalidArgument for an invalid plan or one without drones; kCancelled. Violations the filter
// could not prevent (e.g. two drones that start inside each other's envelope) are not errors:
// they are error diagnostics, and the certificate of the SafeShow fails.
#pragma once

#include <functional>
#include <nlohmann/json_fwd.hpp>
#include <string>

#include "core/common/diagnostic.h"
#include "core/common/error.h"
#include "core/common/params.h"
#include "core/common/progress.h"
#include "core/model/safe_show.h"
#include "core/model/show_plan.h"
#include "core/model/vehicle_preset.h"
#include "core/safety/drone_solver.h"

namespace swan::safety {

struct SafetyParams {
  // Vehicle preset whose limits apply; empty: the plan's (Show::vehicle_preset).
  std::string vehicle_preset;
  // K, MPC steps of the prediction horizon (AxSwarm in SWAN: 50, 6.25 s at 8 Hz).
  int horizon_steps = 50;
  // The waypoints S of eq. 16c: every n-th MPC step of the reference.
  int waypoint_interval_steps = 2;
  // |p_s - Gamma(t_s)| <= tolerance at the waypoints (AxSwarm: 0.1 m).
  double tracking_tolerance_m = 0.1;
  double tracking_weight = 1000.0;
  // w_pos of eq. 16a: predicted acceleration (AxSwarm "smoothness": 10).
  double smoothness_weight = 10.0;
  // w_ctr of eq. 16a: the reference input's second derivative (AxSwarm: 10).
  double input_smoothness_weight = 10.0;
  // The avoidance ellipsoid is the preset envelope times this factor (> 1 leaves room for the
  // solver tolerance, for the neighbours' plan changes, and for the spline between waypoints:
  // the certificate checks the bare envelope in continuous time).
  // 1.3: passing pairs turn about each other between 8 Hz waypoints, and the spline between two
  // clear waypoints comes closer than either (default show: 1.15 left 0.56 after four stale
  // Jacobi pairs; 1.3 with the repair pass gives 1.21).
  double envelope_safety_factor = 1.3;
  // A neighbour becomes a constraint when the predictions come within this multiple of the
  // avoidance ellipsoid.
  double neighbour_activation_factor = 1.6;
  int max_neighbours = 20;
  // Speed, acceleration and thrust limits are the preset's times this factor. The spline through
  // the waypoints overshoots their second differences by up to ~16 % (default show: 3.11 m/s^2
  // from waypoints within 0.95 x 2.83 = 2.69), so 0.8 keeps the exported curve within the limit.
  double limit_margin = 0.8;
  // The flight volume shrunk by this margin on every side but the floor (pads lie on z = 0).
  double geofence_margin_m = 0.05;
  // Rows k < this are fixed by the state and by input continuity and are not constrained.
  int first_constrained_step = 3;
  double rho_init = 10.0;
  double rho_growth = 3.0;
  double rho_max = 1e5;
  int max_iterations = 1000;
  // The rescue solve of a drone-step that did not converge: a gentle rho schedule
  // (drone_solver.h).
  double gentle_rho_init = 1.0;
  double gentle_rho_growth = 1.1;
  double gentle_rho_max = 1e4;
  int gentle_max_iterations = 3000;
  double constraint_tolerance = 0.01;

  [[nodiscard]] Expected<void> Validate() const;
};

const ParamTable<SafetyParams>& SafetyParamTable();

// The solver settings for `params` and `preset`.
SolverSettings MakeSolverSettings(const SafetyParams& params, const VehiclePreset& preset);

struct SafetyStats {
  int drones = 0;
  int steps = 0;
  long long drone_steps = 0;
  long long early_exits = 0;      // the unconstrained minimiser was feasible
  long long converged = 0;        // ADMM converged
  long long relaxed = 0;          // converged only with the tracking tolerance dropped
  long long rescued = 0;          // converged only in the rescue solve (gentle rho schedule)
  long long failures = 0;         // did not converge (best-effort plan kept)
  long long repairs = 0;          // solved again against the neighbours' new predictions
  long long iterations = 0;       // ADMM iterations, all drone-steps
  long long neighbour_pairs = 0;  // active pairs summed over steps
  // Wall-clock time per drone-step solve (ms) and of the whole filter (s). Not deterministic.
  double median_ms = 0.0;
  double p99_ms = 0.0;
  double max_ms = 0.0;
  double total_s = 0.0;
  // Filtered waypoints against the reference Gamma at the same times.
  double rmse_m = 0.0;
  double max_deviation_m = 0.0;
  // The smallest envelope-normalised distance between any two drones' waypoints (bare preset
  // envelope; >= 1 is clear), and how many drone-pair waypoints were below 1.
  double min_waypoint_envelope_distance = 0.0;
  long long waypoint_violations = 0;
};

void to_json(nlohmann::json& j, const SafetyStats& stats);

struct SafetyResult {
  SafeShow safe;
  SafetyStats stats;
  Diagnostics diagnostics;
};

// Hooks for benchmarks and tests (not part of the stage's inputs).
struct FilterOptions {
  // Called after every drone-step solve with the solver, the problem as last solved (its
  // pointers are valid during the call only), the solution kept and our solve time in ms.
  // Called from worker threads concurrently: it must be thread-safe.
  std::function<void(const HorizonSolver&, const DroneProblem&, const DroneSolution&, double)>
      on_solve;
};

Expected<SafetyResult> FilterShow(const ShowPlan& plan, const SafetyParams& params,
                                  const Progress& progress = {}, const FilterOptions& options = {});

}  // namespace swan::safety
