#include "core/safety/safety_filter.h"

#include <tbb/enumerable_thread_specific.h>
#include <tbb/parallel_for.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <limits>
#include <nlohmann/json.hpp>
#include <sstream>

#include "core/safety/cubic_fit.h"
#include "core/safety/neighbour_search.h"

namespace swan::safety {
namespace {

Error Invalid(const std::string& field, const std::string& what) {
  return Error{ErrorCode::kInvalidParams, "safety." + field + " " + what};
}

std::string Num(double v) {
  std::ostringstream s;
  s << v;
  return s.str();
}

double Percentile(std::vector<float>& values, double q) {
  if (values.empty()) return 0.0;
  const auto index = static_cast<std::size_t>(
      std::min<double>(static_cast<double>(values.size() - 1),
                       std::floor(q * static_cast<double>(values.size() - 1) + 0.5)));
  std::nth_element(values.begin(), values.begin() + static_cast<std::ptrdiff_t>(index),
                   values.end());
  return values[index];
}

}  // namespace

Expected<void> SafetyParams::Validate() const {
  if (first_constrained_step >= horizon_steps) {
    return tl::unexpected(
        Invalid("first_constrained_step",
                "= " + std::to_string(first_constrained_step) +
                    " must be below horizon_steps = " + std::to_string(horizon_steps)));
  }
  if (neighbour_activation_factor <= 1.0) {
    return tl::unexpected(Invalid("neighbour_activation_factor",
                                  "= " + Num(neighbour_activation_factor) +
                                      " must be above 1 (neighbours must be found before they "
                                      "are inside the avoidance ellipsoid)"));
  }
  if (gentle_rho_max < gentle_rho_init) {
    return tl::unexpected(Invalid(
        "gentle_rho_max", "= " + Num(gentle_rho_max) +
                              " must be at least gentle_rho_init = " + Num(gentle_rho_init)));
  }
  if (avoidance != "ellipsoid" && avoidance != "halfspace") {
    return tl::unexpected(
        Invalid("avoidance", "= '" + avoidance + "' is unknown; use ellipsoid or halfspace"));
  }
  if (rho_max < rho_init) {
    return tl::unexpected(
        Invalid("rho_max", "= " + Num(rho_max) + " must be at least rho_init = " + Num(rho_init)));
  }
  return {};
}

const ParamTable<SafetyParams>& SafetyParamTable() {
  static const auto table =
      ParamTable<SafetyParams>("safety")
          .String("vehicle_preset", &SafetyParams::vehicle_preset,
                  "Vehicle preset whose limits apply (empty: the plan's)")
          .Int("horizon_steps", &SafetyParams::horizon_steps, "steps", 8, 100,
               "K: MPC prediction horizon at 8 Hz")
          .Int("waypoint_interval_steps", &SafetyParams::waypoint_interval_steps, "steps", 1, 16,
               "Reference waypoints S (eq. 16c) every n-th MPC step")
          .Double("tracking_tolerance_m", &SafetyParams::tracking_tolerance_m, "m", 0.001, 10.0,
                  "Allowed distance from the reference at the waypoints (eq. 16c)")
          .Double("tracking_weight", &SafetyParams::tracking_weight, "", 0.0, 1e7,
                  "Weight of the squared tracking error at the waypoints")
          .Double("smoothness_weight", &SafetyParams::smoothness_weight, "", 0.0, 1e6,
                  "w_pos of eq. 16a: squared predicted acceleration")
          .Double("input_smoothness_weight", &SafetyParams::input_smoothness_weight, "", 1e-6, 1e6,
                  "w_ctr of eq. 16a: squared second derivative of the reference input")
          .Double("envelope_safety_factor", &SafetyParams::envelope_safety_factor, "", 1.0, 3.0,
                  "Avoidance ellipsoid = preset envelope x this (room for tolerance and splines)")
          .Double("neighbour_activation_factor", &SafetyParams::neighbour_activation_factor, "",
                  1.0, 10.0,
                  "Neighbours within this multiple of the avoidance ellipsoid are avoided")
          .Int("max_neighbours", &SafetyParams::max_neighbours, "", 0, 64,
               "Size of the neighbour set J (eq. 16h) per drone")
          .String("avoidance", &SafetyParams::avoidance,
                  "Collision constraint: halfspace (separating planes, safe under Jacobi updates) "
                  "or ellipsoid (AxSwarm's, for comparison)")
          .Double("limit_margin", &SafetyParams::limit_margin, "", 0.5, 1.0,
                  "Speed, acceleration and thrust limits = preset limits x this")
          .Double("geofence_margin_m", &SafetyParams::geofence_margin_m, "m", 0.0, 100.0,
                  "Distance kept from the flight-volume faces (the floor excepted)")
          .Int("first_constrained_step", &SafetyParams::first_constrained_step, "steps", 1, 50,
               "Horizon rows before this are fixed by the state and input continuity")
          .Double("rho_init", &SafetyParams::rho_init, "", 1e-3, 1e6, "ADMM penalty at the start")
          .Double("rho_growth", &SafetyParams::rho_growth, "", 1.0, 100.0,
                  "ADMM penalty growth per iteration")
          .Double("rho_max", &SafetyParams::rho_max, "", 1e-3, 1e9, "ADMM penalty cap")
          .Int("max_iterations", &SafetyParams::max_iterations, "", 1, 100000,
               "ADMM iterations before a solve counts as not converged")
          .Double("gentle_rho_init", &SafetyParams::gentle_rho_init, "", 1e-3, 1e6,
                  "ADMM penalty at the start of a rescue solve")
          .Double("gentle_rho_growth", &SafetyParams::gentle_rho_growth, "", 1.0, 100.0,
                  "ADMM penalty growth per iteration in a rescue solve")
          .Double("gentle_rho_max", &SafetyParams::gentle_rho_max, "", 1e-3, 1e9,
                  "ADMM penalty cap in a rescue solve")
          .Int("gentle_max_iterations", &SafetyParams::gentle_max_iterations, "", 0, 100000,
               "ADMM iterations of a rescue solve (0: no rescue solves)")
          .Double("constraint_tolerance", &SafetyParams::constraint_tolerance, "", 1e-6, 1.0,
                  "Largest constraint violation a converged solve may leave");
  return table;
}

SolverSettings MakeSolverSettings(const SafetyParams& p, const VehiclePreset& preset) {
  SolverSettings s;
  s.horizon_steps = p.horizon_steps;
  s.waypoint_interval_steps = p.waypoint_interval_steps;
  s.first_constrained_step = p.first_constrained_step;
  s.tracking_weight = p.tracking_weight;
  s.smoothness_weight = p.smoothness_weight;
  s.input_smoothness_weight = p.input_smoothness_weight;
  s.tracking_tolerance_m = p.tracking_tolerance_m;
  s.max_speed_mps = preset.max_speed_mps * p.limit_margin;
  s.max_vertical_speed_mps = preset.max_vertical_speed_mps * p.limit_margin;
  s.max_accel_mps2 = preset.max_accel_mps2 * p.limit_margin;
  s.min_thrust_mps2 = preset.min_thrust_mps2 / p.limit_margin;
  s.max_thrust_mps2 = preset.max_thrust_mps2 * p.limit_margin;
  s.box_min_m = preset.flight_volume_m.min().array() + p.geofence_margin_m;
  s.box_min_m.z() = preset.flight_volume_m.min().z();
  s.box_max_m = preset.flight_volume_m.max().array() - p.geofence_margin_m;
  s.envelope_m = preset.Envelope() * p.envelope_safety_factor;
  s.separating_planes = p.avoidance == "halfspace";
  s.rho_init = p.rho_init;
  s.rho_growth = p.rho_growth;
  s.rho_max = p.rho_max;
  s.max_iterations = p.max_iterations;
  s.gentle_rho_init = p.gentle_rho_init;
  s.gentle_rho_growth = p.gentle_rho_growth;
  s.gentle_rho_max = p.gentle_rho_max;
  s.gentle_max_iterations = p.gentle_max_iterations;
  s.constraint_tolerance = p.constraint_tolerance;
  return s;
}

void to_json(nlohmann::json& j, const SafetyStats& s) {
  j = nlohmann::json{{"drones", s.drones},
                     {"steps", s.steps},
                     {"drone_steps", s.drone_steps},
                     {"early_exits", s.early_exits},
                     {"converged", s.converged},
                     {"relaxed", s.relaxed},
                     {"rescued", s.rescued},
                     {"failures", s.failures},
                     {"repairs", s.repairs},
                     {"iterations", s.iterations},
                     {"neighbour_pairs", s.neighbour_pairs},
                     {"median_ms_per_drone_step", s.median_ms},
                     {"p99_ms_per_drone_step", s.p99_ms},
                     {"max_ms_per_drone_step", s.max_ms},
                     {"total_s", s.total_s},
                     {"rmse_m", s.rmse_m},
                     {"max_deviation_m", s.max_deviation_m},
                     {"max_deviation_drone", s.max_deviation_drone},
                     {"max_deviation_time_s", s.max_deviation_time_s},
                     {"off_track_drone_steps", s.off_track_drone_steps},
                     {"min_waypoint_envelope_distance", s.min_waypoint_envelope_distance},
                     {"waypoint_violations", s.waypoint_violations}};
}

Expected<SafetyResult> FilterShow(const ShowPlan& plan, const SafetyParams& params,
                                  const Progress& progress, const FilterOptions& options) {
  using Clock = std::chrono::steady_clock;
  const auto start = Clock::now();
  if (auto ok = params.Validate(); !ok) return tl::unexpected(ok.error());
  if (auto ok = plan.Validate(); !ok) return tl::unexpected(ok.error().WithContext("show plan"));
  const Show& show = plan.show;
  if (show.DroneCount() == 0) {
    return MakeError(ErrorCode::kInvalidArgument, "the show plan has no drones to filter");
  }
  auto preset = FindVehiclePreset(params.vehicle_preset.empty() ? show.vehicle_preset
                                                                : params.vehicle_preset);
  if (!preset) return tl::unexpected(preset.error().WithContext("safety.vehicle_preset"));

  const SolverSettings settings = MakeSolverSettings(params, *preset);
  const HorizonSolver solver(settings);
  const int n = show.DroneCount();
  const int k_steps = settings.horizon_steps;
  const int points = k_steps + 1;
  const double dt = kModelDtS;
  const int steps = std::max(1, static_cast<int>(std::ceil(show.duration_s / dt - 1e-9)));
  const double duration = PolynomialDurationS(k_steps);
  const auto shift = ShiftMatrix(duration, dt);
  const auto sz = [](long long v) { return static_cast<std::size_t>(v); };

  // Per drone: the reference window Gamma(t_i + k dt), the last prediction, the state, the
  // reference polynomial's coefficients (rows: axes).
  std::vector<Eigen::Vector3d> reference(sz(n) * sz(points));
  std::vector<Eigen::Vector3d> previous(sz(n) * sz(points));
  std::vector<Eigen::Vector3d> next(sz(n) * sz(points));
  std::vector<Eigen::Vector3d> aligned(sz(n) * sz(points));
  std::vector<Eigen::Vector3d> position(sz(n));
  std::vector<Eigen::Vector3d> velocity(sz(n));
  std::vector<Eigen::Matrix<double, 3, kCoefficientCount>> zeta(sz(n));
  std::vector<Eigen::Vector3d> waypoints(sz(n) * sz(steps + 1));
  std::vector<float> times_ms(sz(n) * sz(steps));
  std::vector<SolveStatus> status(sz(n));
  // Per drone: MPC steps since its last solve (consecutive fallbacks to the shifted plan).
  std::vector<int> stale(sz(n), 0);
  std::vector<int> next_stale(sz(n), 0);
  std::vector<int> iterations(sz(n));
  std::vector<char> relaxed(sz(n));
  std::vector<char> rescued(sz(n));
  std::vector<double> deviation(sz(n));
  std::vector<Eigen::Vector3d> end_velocity(sz(n));
  std::vector<Eigen::Vector3d> step_position(sz(n));
  std::vector<Eigen::Vector3d> step_velocity(sz(n));
  std::vector<Eigen::Matrix<double, 3, kCoefficientCount>> step_zeta(sz(n));
  const Eigen::Vector3d inv_envelope = preset->Envelope().cwiseInverse();
  for (int d = 0; d < n; ++d) {
    const PiecewisePolynomial& path = show.drones[sz(d)].path;
    for (int k = 0; k < points; ++k) reference[sz(d) * sz(points) + sz(k)] = path.Evaluate(k * dt);
    position[sz(d)] = path.Evaluate(0.0);
    velocity[sz(d)] = path.Evaluate(0.0, 1);
    const Eigen::Vector3d acc = path.Evaluate(0.0, 2);
    for (int a = 0; a < 3; ++a) {
      zeta[sz(d)].row(a).setZero();
      zeta[sz(d)].row(a).head<kFixedCount>() =
          FixedCoefficients(position[sz(d)][a], velocity[sz(d)][a], acc[a], duration).transpose();
    }
    waypoints[sz(d) * sz(steps + 1)] = position[sz(d)];
  }

  NeighbourSearchSettings search;
  search.envelope_m = settings.envelope_m;
  search.activation = params.neighbour_activation_factor;
  search.max_neighbours = params.max_neighbours;
  search.symmetric = settings.separating_planes;
  tbb::enumerable_thread_specific<SolverWorkspace> workspaces;
  tbb::enumerable_thread_specific<std::vector<Neighbour>> neighbour_lists;

  SafetyResult result;
  SafetyStats& stats = result.stats;
  stats.drones = n;
  stats.steps = steps;
  double squared_error = 0.0;
  constexpr int kMaxListed = 20;
  int listed_failures = 0;

  for (int i = 0; i < steps; ++i) {
    if (progress.IsCancelled()) return MakeError(ErrorCode::kCancelled, "safety filter cancelled");
    // Neighbours' predictions from step i - 1, shifted to step i (the reference at step 0), the
    // last row extrapolated linearly. Rows 0 .. K - 1 are the previous plan shifted in time, which
    // is what a failed solve falls back to (the model predicts the same positions), so with
    // separating planes the fallback keeps to its side of every plane built from them.
    if (i == 0) {
      aligned = reference;
    } else {
      tbb::parallel_for(0, n, [&](int d) {
        const std::size_t o = sz(d) * sz(points);
        for (int k = 0; k < k_steps; ++k) aligned[o + sz(k)] = previous[o + sz(k) + 1];
        aligned[o + sz(k_steps)] = 2.0 * previous[o + sz(k_steps)] - previous[o + sz(k_steps) - 1];
      });
    }
    const NeighbourSets sets = FindNeighbours(aligned, points, search);
    stats.neighbour_pairs += sets.pair_count;

    if (i > 0) {
      tbb::parallel_for(0, n, [&](int d) {
        const std::size_t o = sz(d) * sz(points);
        for (int k = 0; k < k_steps; ++k) reference[o + sz(k)] = reference[o + sz(k) + 1];
        reference[o + sz(k_steps)] = show.drones[sz(d)].path.Evaluate((i + k_steps) * dt);
      });
    }
    // The state at the start of the step, for drones solved a second time (repair below).
    step_position = position;
    step_velocity = velocity;
    step_zeta = zeta;

    // One drone-step against the neighbours' predictions in `against` (K + 1 rows per drone).
    const auto solve_drone = [&](int d, const std::vector<Eigen::Vector3d>& against) {
      const auto t0 = Clock::now();
      const std::size_t o = sz(d) * sz(points);
      DroneProblem problem;
      problem.drone = d;
      problem.step = i;
      problem.position_m = step_position[sz(d)];
      problem.velocity_mps = step_velocity[sz(d)];
      Eigen::Matrix<double, 3, kCoefficientCount> shifted = step_zeta[sz(d)];
      if (i > 0) shifted = step_zeta[sz(d)] * shift.transpose();
      problem.fixed = shifted.leftCols<kFixedCount>();
      problem.warm = shifted.rightCols<kFreeCount>();
      problem.has_warm = i > 0;
      problem.reference = &reference[o];
      auto& list = neighbour_lists.local();
      list.clear();
      for (int m = sets.offsets[sz(d)]; m < sets.offsets[sz(d) + 1]; ++m) {
        const int j = sets.indices[sz(m)];
        list.push_back(Neighbour{j, &against[sz(j) * sz(points)], k_steps - 1 - stale[sz(j)]});
      }
      problem.neighbours = list;
      problem.own_prediction = &aligned[o];
      problem.own_trusted_rows = k_steps - 1 - stale[sz(d)];
      SolverWorkspace& ws = workspaces.local();
      problem.enforce_waypoints = list.empty();
      DroneSolution solution = solver.Solve(problem, ws);
      int its = solution.iterations;
      relaxed[sz(d)] = problem.enforce_waypoints ? 0 : 1;
      if (solution.status == SolveStatus::kNotConverged && problem.enforce_waypoints) {
        problem.enforce_waypoints = false;
        DroneSolution again = solver.Solve(problem, ws);
        its += again.iterations;
        relaxed[sz(d)] = 1;
        if (again.status != SolveStatus::kNotConverged ||
            again.max_violation < solution.max_violation) {
          solution = std::move(again);
        }
      }
      // A rescue solve: relaxed, with `change` applied to the problem; kept when it converges
      // (or, with `or_less`, when it violates less than the solution so far).
      rescued[sz(d)] = 0;
      const auto rescue = [&](auto&& change, bool or_less) {
        problem.enforce_waypoints = false;
        change(problem);
        DroneSolution again = solver.Solve(problem, ws);
        its += again.iterations;
        relaxed[sz(d)] = 1;
        if (again.status != SolveStatus::kNotConverged) {
          rescued[sz(d)] = 1;
          solution = std::move(again);
        } else if (or_less && again.max_violation < solution.max_violation) {
          solution = std::move(again);
        }
      };
      // Separating planes: without the separation growth the previous plan is feasible.
      if (solution.status == SolveStatus::kNotConverged && settings.separating_planes && i > 0 &&
          !list.empty()) {
        rescue([](DroneProblem& p) { p.separation_growth = 0.0; }, false);
      }
      if (solution.status == SolveStatus::kNotConverged && params.gentle_max_iterations > 0) {
        rescue([](DroneProblem& p) { p.gentle = true; }, true);
      }
      if (solution.status == SolveStatus::kNotConverged && i > 0) {
        // The previous plan shifted in time: it satisfies input continuity by construction.
        // With separating planes it is the prediction the neighbours' planes were built from, so
        // it keeps to this drone's side of each of them (drone_solver.h) whatever the neighbours
        // do now, and the last ADMM iterate has no such guarantee; otherwise the one that
        // violates less is kept.
        DroneSolution kept = solver.Predict(problem, problem.warm);
        if (settings.separating_planes || kept.max_violation <= solution.max_violation) {
          solution = std::move(kept);
        }
      }
      status[sz(d)] = solution.status;
      next_stale[sz(d)] =
          solution.status == SolveStatus::kNotConverged && i > 0 ? stale[sz(d)] + 1 : 0;
      iterations[sz(d)] = its;
      zeta[sz(d)].leftCols<kFixedCount>() = problem.fixed;
      zeta[sz(d)].rightCols<kFreeCount>() = solution.free;
      for (int k = 0; k < points; ++k) next[o + sz(k)] = solution.positions[sz(k)];
      position[sz(d)] = solution.positions[1];
      velocity[sz(d)] = solution.velocities[1];
      waypoints[sz(d) * sz(steps + 1) + sz(i + 1)] = solution.positions[1];
      deviation[sz(d)] = (solution.positions[1] - reference[o + 1]).norm();
      const double ms = std::chrono::duration<double, std::milli>(Clock::now() - t0).count();
      times_ms[sz(i) * sz(n) + sz(d)] += static_cast<float>(ms);
      if (options.on_solve) options.on_solve(solver, problem, solution, ms);
    };
    tbb::parallel_for(0, n, [&](int d) { solve_drone(d, aligned); });

    // Repair (Gauss-Seidel, in drone order, so the result does not depend on threads). Under
    // Jacobi updates both drones of a pair avoid the other's previous prediction and may step
    // into the same space; a drone whose solve failed, or whose new prediction enters a
    // neighbour's new prediction (bare envelope), is solved again against the neighbours' new
    // predictions, the later-repaired drones seeing the earlier repairs. Rarely needed (about
    // 0.2 % of drone-steps on the default show), so it runs sequentially.
    for (int d = 0; d < n && !settings.separating_planes; ++d) {
      bool needs = status[sz(d)] == SolveStatus::kNotConverged;
      for (int m = sets.offsets[sz(d)]; !needs && m < sets.offsets[sz(d) + 1]; ++m) {
        const int j = sets.indices[sz(m)];
        for (int k = 1; k < points; ++k) {
          const Eigen::Vector3d gap =
              next[sz(d) * sz(points) + sz(k)] - next[sz(j) * sz(points) + sz(k)];
          if (gap.cwiseProduct(inv_envelope).squaredNorm() < 1.0) {
            needs = true;
            break;
          }
        }
      }
      if (!needs) continue;
      ++stats.repairs;
      solve_drone(d, next);
    }
    std::swap(previous, next);
    std::swap(stale, next_stale);

    for (int d = 0; d < n; ++d) {
      ++stats.drone_steps;
      stats.iterations += iterations[sz(d)];
      squared_error += deviation[sz(d)] * deviation[sz(d)];
      if (deviation[sz(d)] > stats.max_deviation_m) {
        stats.max_deviation_m = deviation[sz(d)];
        stats.max_deviation_drone = d;
        stats.max_deviation_time_s = (i + 1) * dt;  // the deviation is of waypoint i + 1
      }
      if (deviation[sz(d)] > kOffTrackM) ++stats.off_track_drone_steps;
      switch (status[sz(d)]) {
        case SolveStatus::kUnconstrained:
          ++stats.early_exits;
          break;
        case SolveStatus::kConverged:
          ++(relaxed[sz(d)] ? stats.relaxed : stats.converged);
          if (rescued[sz(d)]) ++stats.rescued;
          break;
        case SolveStatus::kNotConverged:
          ++stats.failures;
          if (listed_failures++ < kMaxListed) {
            result.diagnostics.push_back(
                Diagnostic{Severity::kWarning, "safety.solve-failed", d, i * dt,
                           "the MPC solve did not converge; the drone keeps its previous plan"});
          }
          break;
      }
    }
    progress.Report(static_cast<double>(i + 1) / steps, "MPC step");
  }
  for (int d = 0; d < n; ++d) end_velocity[sz(d)] = velocity[sz(d)];

  // The filter's own check of its waypoints with the bare envelope (the certificate of the
  // exported splines is the verifier's).
  NeighbourSearchSettings check;
  check.envelope_m = preset->Envelope();
  check.activation = 2.0;
  check.max_neighbours = 1;
  stats.min_waypoint_envelope_distance = std::numeric_limits<double>::infinity();
  int listed_violations = 0;
  {
    std::vector<Eigen::Vector3d> at(sz(n));
    for (int i = 0; i <= steps; ++i) {
      for (int d = 0; d < n; ++d) at[sz(d)] = waypoints[sz(d) * sz(steps + 1) + sz(i)];
      const NeighbourSets close = FindNeighbours(at, 1, check);
      for (int d = 0; d < n; ++d) {
        for (int m = close.offsets[sz(d)]; m < close.offsets[sz(d) + 1]; ++m) {
          const double dist = close.distances[sz(m)];
          const int j = close.indices[sz(m)];
          stats.min_waypoint_envelope_distance =
              std::min(stats.min_waypoint_envelope_distance, dist);
          if (dist < 1.0 && d < j) {
            ++stats.waypoint_violations;
            if (listed_violations++ < kMaxListed) {
              result.diagnostics.push_back(Diagnostic{
                  Severity::kError, "safety.violation", d, i * dt,
                  "drone " + std::to_string(d) + " is inside the envelope of drone " +
                      std::to_string(j) + " (normalised distance " + Num(dist) +
                      " < 1) and the filter could not separate them; check the plan (e.g. two "
                      "drones on one pad or one waypoint)"});
            }
          }
        }
      }
    }
  }

  // ADMM meets the flight-volume constraint only to its tolerance, and a failed drone keeps a
  // plan that may not meet it at all; the waypoints are projected into the volume so the geofence
  // holds on the points the fit passes through (a drone resting on its pad at z = 0 must not dip
  // below the ground). Except at the floor, the projection keeps kExportFitRoomM inside (at most
  // the geofence margin): the export's trajectory fit may stray by its bound (1 cm by default),
  // and on the default show waypoints projected onto the volume's faces exported 6.7 mm outside.
  constexpr double kExportFitRoomM = 0.015;
  const double room = std::min(params.geofence_margin_m, kExportFitRoomM);
  Eigen::Vector3d lowest = preset->flight_volume_m.min().array() + room;
  lowest.z() = preset->flight_volume_m.min().z();
  const Eigen::Vector3d highest = preset->flight_volume_m.max().array() - room;
  for (auto& w : waypoints) w = w.cwiseMax(lowest).cwiseMin(highest);

  SafeShow& safe = result.safe;
  safe.control_rate_hz = kModelRateHz;
  safe.show.vehicle_preset = preset->name;
  safe.show.plane = show.plane;
  safe.show.duration_s = steps * dt;
  safe.show.drones.resize(sz(n));
  tbb::parallel_for(0, n, [&](int d) {
    DroneTrack& track = safe.show.drones[sz(d)];
    const DroneTrack& source = show.drones[sz(d)];
    track.leds = source.leds;
    track.phases = source.phases;
    track.pad_m = source.pad_m;
    track.path = FitClampedCubic(std::span(&waypoints[sz(d) * sz(steps + 1)], sz(steps + 1)), 0.0,
                                 dt, show.drones[sz(d)].path.Evaluate(0.0, 1), end_velocity[sz(d)]);
  });

  stats.rmse_m = std::sqrt(squared_error / static_cast<double>(std::max(1LL, stats.drone_steps)));
  stats.median_ms = Percentile(times_ms, 0.5);
  stats.p99_ms = Percentile(times_ms, 0.99);
  stats.max_ms = times_ms.empty() ? 0.0 : *std::max_element(times_ms.begin(), times_ms.end());
  stats.total_s = std::chrono::duration<double>(Clock::now() - start).count();
  if (stats.failures > 0) {
    result.diagnostics.push_back(
        Diagnostic{Severity::kWarning, "safety.failures", std::nullopt, std::nullopt,
                   std::to_string(stats.failures) + " of " + std::to_string(stats.drone_steps) +
                       " drone-steps did not converge and kept their previous plan"});
  }
  if (stats.relaxed > 0) {
    result.diagnostics.push_back(Diagnostic{
        Severity::kInfo, "safety.tracking-relaxed", std::nullopt, std::nullopt,
        std::to_string(stats.relaxed) + " drone-steps gave up the tracking tolerance of " +
            Num(params.tracking_tolerance_m) + " m to stay safe (largest deviation " +
            Num(stats.max_deviation_m) + " m, drone " + std::to_string(stats.max_deviation_drone) +
            " at t = " + Num(stats.max_deviation_time_s) + " s)"});
  }
  if (stats.waypoint_violations > 0) {
    result.diagnostics.push_back(
        Diagnostic{Severity::kError, "safety.violations", std::nullopt, std::nullopt,
                   std::to_string(stats.waypoint_violations) +
                       " waypoint pairs remain inside the envelope; the show must not fly"});
  }
  return result;
}

}  // namespace swan::safety
