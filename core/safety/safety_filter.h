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
// the result is bit-identical for any thread count or order. The prediction that stands for a
// drone is its fallback: its previous plan shifted in time (the model predicts the same
// positions; the last row is extrapolated linearly). Neighbour sets are symmetric (a pair kept by
// either drone is in both sets).
//
// Responsibility: both drones of a close pair avoid each other, each keeping to its own side of
// one separating plane per pair and row (drone_solver.h), rather than AMSwarm 2.0's split that
// gives each pair to one drone. With a shared plane the split is of room, not of duty: both
// solves see the same plane, so a pair is clear whichever of the two solves succeed, and a drone
// that falls back to its previous plan stays on its side of every plane that was built from it.
// Giving the pair to one drone would halve the constraints but put the pair's safety on one
// stale solve. Measured on CrossingPlan(50, 3, 8) (50 drones through one point): with the
// planes 1 failed drone-step of 4,800 and a certificate minimum of 1.11 envelope radii; with
// AxSwarm's ellipsoid form (avoidance = "ellipsoid", kept for comparison, with a sequential
// Gauss-Seidel repair pass of the drones that still meet) 1,103 failures and 0.34.
//
// Priorities when constraints conflict: safety (collision, speed, thrust, acceleration, flight
// volume) before tracking. A drone with active neighbours is solved with the tracking tolerance
// (16c) dropped from the constraints (tracking stays in the cost, so it deviates only as far as
// avoidance needs): a "relaxed" step; the references of a conflict usually make the tolerance
// infeasible, and trying it first doubled the time of exactly the slow solves. A drone without
// neighbours whose solve does not converge is solved again relaxed. A drone-step that still
// does not converge is solved once more without the separation growth (the previous plan is then
// feasible), and once more with the gentle rho schedule (a "rescue", drone_solver.h). If that
// fails too (a "failure"), the drone keeps its previous plan shifted in time, which keeps to its
// side of every plane (with ellipsoid avoidance: that or the solver's last iterate, whichever
// violates less; at the first step there is no previous plan). All are counted, and failures
// become diagnostics.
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
  // "halfspace": separating planes between the two previous predictions, safe under the Jacobi
  // scheme by construction (see the file comment); "ellipsoid": AxSwarm's collision constraint
  // (outside the neighbours' envelopes around their previous predictions), for comparison.
  std::string avoidance = "halfspace";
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

// A waypoint this far from the reference is counted as off track in SafetyStats.
inline constexpr double kOffTrackM = 1.0;

struct SafetyStats {
  int drones = 0;
  int steps = 0;
  long long drone_steps = 0;
  long long early_exits = 0;      // the unconstrained minimiser was feasible
  long long converged = 0;        // ADMM converged
  long long relaxed = 0;          // converged only with the tracking tolerance dropped
  long long rescued = 0;          // converged only in a rescue solve (no separation growth,
                                  // or the gentle rho schedule)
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
  int max_deviation_drone = -1;  // where the largest deviation was (drone, waypoint time)
  double max_deviation_time_s = 0.0;
  long long off_track_drone_steps = 0;  // waypoints more than kOffTrackM from the reference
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
