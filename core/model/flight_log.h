// The simulator's output: where every drone actually was, sampled at a fixed rate over show time.
// Written by the `simulate` stage, read by the `report` stage (metrics against the reference).
//
// Units: metres, seconds; positions in the world frame of DESIGN.md §5 (z up, pads on z = 0).
// Sample f lies at show time start_time_s + f / rate_hz. A drone that is not flying (on its pad,
// motors off) has airborne = 0 and its pad position.
#pragma once

#include <Eigen/Core>
#include <cstdint>
#include <filesystem>
#include <string>
#include <vector>

#include "core/common/error.h"
#include "core/common/progress.h"

namespace swan {

struct FlightLog {
  double rate_hz = 0.0;       // samples per second, > 0
  double start_time_s = 0.0;  // show time of sample 0
  int drone_count = 0;
  int frame_count = 0;
  // (frame, drone, axis) in C order: frame_count * drone_count * 3 values.
  std::vector<float> positions_m;
  // (frame, drone): 1 while the drone flies, 0 while it sits on its pad.
  std::vector<std::uint8_t> airborne;

  // What produced the log (stored in flight_log.json, shown by the report).
  std::string vehicle_model;        // e.g. "crazyflie-2.1 rigid body"
  double physics_rate_hz = 0.0;     // integration rate
  double command_latency_s = 0.0;   // delay between the reference and the vehicle's setpoint
  double position_noise_m = 0.0;    // standard deviation of the position estimate error
  double velocity_noise_mps = 0.0;  // standard deviation of the velocity estimate error
  std::uint64_t seed = 0;           // the noise seed

  // An empty log of frame_count x drone_count samples (positions zero, not airborne).
  static FlightLog Make(int frame_count, int drone_count, double rate_hz, double start_time_s);

  [[nodiscard]] double TimeOf(int frame) const {
    return start_time_s + static_cast<double>(frame) / rate_hz;
  }
  [[nodiscard]] std::size_t Index(int frame, int drone) const {
    return static_cast<std::size_t>(frame) * static_cast<std::size_t>(drone_count) +
           static_cast<std::size_t>(drone);
  }
  [[nodiscard]] Eigen::Vector3d Position(int frame, int drone) const;
  void SetPosition(int frame, int drone, const Eigen::Vector3d& p);
  [[nodiscard]] bool Airborne(int frame, int drone) const {
    return airborne[Index(frame, drone)] != 0;
  }
  // Show time of the last sample; start_time_s for an empty log.
  [[nodiscard]] double EndTime() const;

  // kInvalidArgument naming the field: a rate that is not positive and finite, negative counts,
  // array sizes that do not match the counts, non-finite positions, negative noise or latency.
  [[nodiscard]] Expected<void> Validate() const;
};

// Writes `dir`/flight_log.json {format: "swan-flight-log", version: 1, rate_hz, start_time_s,
// frame_count, drone_count, vehicle_model, physics_rate_hz, command_latency_s, position_noise_m,
// velocity_noise_mps, seed}, `dir`/positions.npy float32 (T, N, 3) and `dir`/airborne.npy uint8
// (T, N). kInvalidArgument if `log` fails Validate(); kIo; kCancelled.
Expected<void> SaveFlightLog(const FlightLog& log, const std::filesystem::path& dir,
                             const Progress& progress = {});

// Reads and validates an artifact written by SaveFlightLog. kNotFound if `dir` or a file is
// missing; kCorruptData naming the file and the fault; kCancelled.
Expected<FlightLog> LoadFlightLog(const std::filesystem::path& dir, const Progress& progress = {});

}  // namespace swan
