// The `simulate` stage's typed function: flies every drone of a SafeShow in the rigid-body
// quadrotor simulator (quadrotor.h) and logs where it actually went.
//
// Each drone is simulated independently (no aerodynamic interaction, no collisions: contacts are
// found afterwards from the log by the report's footprint check), in parallel with oneTBB. The
// result is bit-identical for the same inputs and seed with any thread count: each drone draws its
// estimate noise from its own stream Rng(seed).Stream(drone).
//
// Timeline: the vehicle receives the reference delayed by command_latency_s (the radio and
// onboard pipeline; the paper measured ~0.3 s on hardware), i.e. at show time t it tracks the
// position, velocity and acceleration of the trajectory at t - latency. While the delayed
// reference's phase is kGround the drone sits on its pad with the motors off; otherwise it flies.
// The log covers show time [0, duration_s + command_latency_s] at log_rate_hz.
#pragma once

#include <cstdint>

#include "core/common/diagnostic.h"
#include "core/common/error.h"
#include "core/common/params.h"
#include "core/common/progress.h"
#include "core/model/flight_log.h"
#include "core/model/safe_show.h"
#include "core/simulate/quadrotor.h"

namespace swan::simulate {

struct SimulateParams {
  // Physics and controller rate. The Crazyflie's onboard attitude loop runs at 500 Hz.
  int physics_rate_hz = 500;
  // Rate of the logged positions; must divide physics_rate_hz.
  int log_rate_hz = 50;
  // Delay between the reference and the vehicle's setpoint (paper: ~0.3 s on hardware).
  double command_latency_s = 0.3;
  // Standard deviations of the white noise on the position and velocity estimates the controller
  // sees (Lighthouse positioning is millimetre-level).
  double position_noise_m = 0.002;
  double velocity_noise_mps = 0.01;
  // Closed-loop natural frequencies of the position (horizontal, vertical) and attitude
  // (roll/pitch) loops of the geometric controller.
  double position_bandwidth_radps = 4.0;
  double vertical_bandwidth_radps = 5.0;
  double attitude_bandwidth_radps = 30.0;
  // Seeds the estimate noise (the stage combines it with the project seed).
  std::uint64_t seed = 0;

  // kInvalidParams naming the field: a log rate that does not divide the physics rate.
  [[nodiscard]] Expected<void> Validate() const;
};

const ParamTable<SimulateParams>& SimulateParamTable();

struct SimulateResult {
  FlightLog log;
  // simulate.summary (info), simulate.worst-tracking (info: the drone furthest from its
  // reference), simulate.saturated (warning: the controller at its acceleration, tilt or
  // rotor limits for over 1 % of the flight).
  Diagnostics diagnostics;
  // The largest distance between a drone and its (delayed) reference while flying, metres.
  double max_tracking_error_m = 0.0;
};

// kInvalidArgument if `show` fails Validate(); kInvalidParams if `params` fails Validate();
// kCancelled when `progress` is cancelled (checked between drones).
Expected<SimulateResult> SimulateShow(const SafeShow& show, const SimulateParams& params,
                                      const Progress& progress = {});

}  // namespace swan::simulate
