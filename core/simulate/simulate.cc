#include "core/simulate/simulate.h"

#include <tbb/blocked_range.h>
#include <tbb/parallel_for.h>

#include <atomic>
#include <cmath>
#include <string>

#include "core/common/rng.h"

namespace swan::simulate {
namespace {

// Longest show the simulator accepts, in log frames (a corrupt duration would otherwise allocate
// without bound).
constexpr double kMaxLogFrames = 1.0e8;

struct DroneOutcome {
  double max_error_m = 0.0;
  std::int64_t flying_steps = 0;
  std::int64_t saturated_steps = 0;
};

}  // namespace

const ParamTable<SimulateParams>& SimulateParamTable() {
  static const auto table =
      ParamTable<SimulateParams>("simulate")
          .Int("physics_rate_hz", &SimulateParams::physics_rate_hz, "Hz", 400, 10000,
               "Physics (RK4) and controller rate")
          .Int("log_rate_hz", &SimulateParams::log_rate_hz, "Hz", 1, 1000,
               "Rate of the logged positions; must divide physics_rate_hz")
          .Double("command_latency_s", &SimulateParams::command_latency_s, "s", 0.0, 5.0,
                  "Delay from the reference to the vehicle's setpoint (paper: ~0.3 s)")
          .Double("position_noise_m", &SimulateParams::position_noise_m, "m", 0.0, 1.0,
                  "Std. dev. of the position estimate's noise")
          .Double("velocity_noise_mps", &SimulateParams::velocity_noise_mps, "m/s", 0.0, 10.0,
                  "Std. dev. of the velocity estimate's noise")
          .Double("position_bandwidth_radps", &SimulateParams::position_bandwidth_radps, "rad/s",
                  0.5, 20.0, "Horizontal position loop natural frequency")
          .Double("vertical_bandwidth_radps", &SimulateParams::vertical_bandwidth_radps, "rad/s",
                  0.5, 20.0, "Vertical position loop natural frequency")
          .Double("attitude_bandwidth_radps", &SimulateParams::attitude_bandwidth_radps, "rad/s",
                  5.0, 100.0, "Roll/pitch attitude loop natural frequency");
  return table;
}

Expected<void> SimulateParams::Validate() const {
  if (physics_rate_hz <= 0 || log_rate_hz <= 0 || physics_rate_hz % log_rate_hz != 0) {
    return MakeError(ErrorCode::kInvalidParams,
                     "simulate.log_rate_hz " + std::to_string(log_rate_hz) +
                         " must divide simulate.physics_rate_hz " +
                         std::to_string(physics_rate_hz) + "; choose e.g. 50 for 500 Hz physics");
  }
  for (const auto& [name, value] : {std::pair{"command_latency_s", command_latency_s},
                                    std::pair{"position_noise_m", position_noise_m},
                                    std::pair{"velocity_noise_mps", velocity_noise_mps}}) {
    if (!std::isfinite(value) || value < 0.0) {
      return MakeError(ErrorCode::kInvalidParams, std::string("simulate.") + name + " " +
                                                      std::to_string(value) +
                                                      " must be a non-negative number");
    }
  }
  for (const auto& [name, value] :
       {std::pair{"position_bandwidth_radps", position_bandwidth_radps},
        std::pair{"vertical_bandwidth_radps", vertical_bandwidth_radps},
        std::pair{"attitude_bandwidth_radps", attitude_bandwidth_radps}}) {
    if (!std::isfinite(value) || value <= 0.0) {
      return MakeError(ErrorCode::kInvalidParams, std::string("simulate.") + name + " " +
                                                      std::to_string(value) +
                                                      " must be a positive number");
    }
  }
  return {};
}

Expected<SimulateResult> SimulateShow(const SafeShow& safe, const SimulateParams& params,
                                      const Progress& progress) {
  if (auto ok = safe.Validate(); !ok) {
    return tl::unexpected(ok.error().WithContext("cannot simulate the show"));
  }
  if (auto ok = params.Validate(); !ok) return tl::unexpected(ok.error());
  const Show& show = safe.show;
  const double end_time_s = show.duration_s + params.command_latency_s;
  const double frames_real = std::floor(end_time_s * params.log_rate_hz + 1e-9) + 1.0;
  if (frames_real > kMaxLogFrames) {
    return MakeError(ErrorCode::kInvalidArgument,
                     "the show's duration " + std::to_string(show.duration_s) +
                         " s is too long to log at simulate.log_rate_hz " +
                         std::to_string(params.log_rate_hz) + "; lower the log rate");
  }
  const int frame_count = static_cast<int>(frames_real);
  const int drone_count = show.DroneCount();
  const int steps_per_frame = params.physics_rate_hz / params.log_rate_hz;
  const std::int64_t total_steps = static_cast<std::int64_t>(frame_count - 1) * steps_per_frame;
  const double physics_rate = params.physics_rate_hz;
  const double dt = 1.0 / physics_rate;

  SimulateResult result;
  FlightLog& log = result.log;
  log = FlightLog::Make(frame_count, drone_count, params.log_rate_hz, 0.0);
  const QuadrotorModel model = QuadrotorModel::Crazyflie();
  log.vehicle_model = "crazyflie-2.1 rigid body, geometric SE(3) controller, RK4";
  log.physics_rate_hz = physics_rate;
  log.command_latency_s = params.command_latency_s;
  log.position_noise_m = params.position_noise_m;
  log.velocity_noise_mps = params.velocity_noise_mps;
  log.seed = params.seed;

  ControllerGains gains;
  gains.position_wn_radps =
      Eigen::Vector3d(params.position_bandwidth_radps, params.position_bandwidth_radps,
                      params.vertical_bandwidth_radps);
  gains.attitude_wn_radps.head<2>().setConstant(params.attitude_bandwidth_radps);
  const GeometricController controller(model, gains);
  const Rng root(params.seed);

  std::vector<DroneOutcome> outcomes(static_cast<std::size_t>(drone_count));
  std::atomic<int> done{0};
  std::atomic<bool> cancelled{false};
  tbb::parallel_for(
      tbb::blocked_range<int>(0, drone_count, 1), [&](const tbb::blocked_range<int>& r) {
        for (int d = r.begin(); d != r.end(); ++d) {
          if (cancelled.load(std::memory_order_relaxed) || progress.IsCancelled()) {
            cancelled.store(true, std::memory_order_relaxed);
            return;
          }
          const DroneTrack& track = show.drones[static_cast<std::size_t>(d)];
          Rng rng = root.Stream(static_cast<std::uint64_t>(d));
          DroneOutcome& outcome = outcomes[static_cast<std::size_t>(d)];
          QuadrotorState state;
          state.position_m = track.pad_m;
          bool flying = false;
          for (std::int64_t k = 0;; ++k) {
            if (k % steps_per_frame == 0) {
              const int frame = static_cast<int>(k / steps_per_frame);
              log.SetPosition(frame, d, state.position_m);
              log.airborne[log.Index(frame, d)] = flying ? 1 : 0;
            }
            if (k == total_steps) break;
            const double command_time =
                static_cast<double>(k) / physics_rate - params.command_latency_s;
            if (track.PhaseAt(command_time) == FlightPhase::kGround) {
              if (flying || state.position_m != track.pad_m) {
                // Motors off: the drone rests on its pad.
                state = QuadrotorState();
                state.position_m = track.pad_m;
                flying = false;
              }
              continue;
            }
            flying = true;
            TrackingSetpoint setpoint;
            setpoint.position_m = track.path.Evaluate(command_time, 0);
            setpoint.velocity_mps = track.path.Evaluate(command_time, 1);
            setpoint.accel_mps2 = track.path.Evaluate(command_time, 2);
            QuadrotorState estimate = state;
            if (params.position_noise_m > 0.0) {
              for (int a = 0; a < 3; ++a)
                estimate.position_m[a] += rng.Normal(0.0, params.position_noise_m);
            }
            if (params.velocity_noise_mps > 0.0) {
              for (int a = 0; a < 3; ++a) {
                estimate.velocity_mps[a] += rng.Normal(0.0, params.velocity_noise_mps);
              }
            }
            bool saturated = false;
            const Eigen::Vector4d rpm = controller.Control(estimate, setpoint, &saturated);
            ++outcome.flying_steps;
            if (saturated) ++outcome.saturated_steps;
            outcome.max_error_m =
                std::max(outcome.max_error_m, (state.position_m - setpoint.position_m).norm());
            StepQuadrotor(model, rpm, dt, state);
          }
          const int finished = done.fetch_add(1, std::memory_order_relaxed) + 1;
          progress.Report(static_cast<double>(finished) / std::max(drone_count, 1), "simulating");
        }
      });
  if (cancelled.load() || progress.IsCancelled()) {
    return MakeError(ErrorCode::kCancelled, "the simulation was cancelled");
  }

  std::int64_t flying_steps = 0;
  std::int64_t saturated_steps = 0;
  int worst_drone = -1;
  for (int d = 0; d < drone_count; ++d) {
    const DroneOutcome& o = outcomes[static_cast<std::size_t>(d)];
    flying_steps += o.flying_steps;
    saturated_steps += o.saturated_steps;
    if (o.max_error_m > result.max_tracking_error_m) {
      result.max_tracking_error_m = o.max_error_m;
      worst_drone = d;
    }
  }
  const double saturated_share =
      flying_steps > 0 ? static_cast<double>(saturated_steps) / static_cast<double>(flying_steps)
                       : 0.0;
  result.diagnostics.push_back(Diagnostic{
      Severity::kInfo, "simulate.summary", std::nullopt, std::nullopt,
      "flew " + std::to_string(drone_count) + " drones over " + std::to_string(end_time_s) +
          " s at " + std::to_string(params.physics_rate_hz) +
          " Hz; largest distance from the "
          "delayed reference " +
          std::to_string(result.max_tracking_error_m) + " m"});
  // The controller at its bounds (acceleration, tilt, rotor range) for more than 1 % of the
  // flight means the show asks more than the vehicle can give.
  constexpr double kSaturationWarningShare = 0.01;
  if (saturated_share > kSaturationWarningShare) {
    result.diagnostics.push_back(Diagnostic{
        Severity::kWarning, "simulate.saturated", std::nullopt, std::nullopt,
        "the controller was at its acceleration, tilt or rotor limits for " +
            std::to_string(100.0 * saturated_share) +
            " % of the flight: the show asks more than the vehicle can give; lower the preset's "
            "speed and acceleration limits or run the safety filter"});
  }
  if (worst_drone >= 0) {
    result.diagnostics.push_back(Diagnostic{
        Severity::kInfo, "simulate.worst-tracking", worst_drone, std::nullopt,
        "drone " + std::to_string(worst_drone) + " strayed furthest from its reference: " +
            std::to_string(result.max_tracking_error_m) + " m"});
  }
  progress.Report(1.0, "simulated");
  return result;
}

}  // namespace swan::simulate
