#include "core/model/flight_log.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <nlohmann/json.hpp>

#include "core/model/artifact_io.h"

namespace swan {
namespace fs = std::filesystem;

namespace {

constexpr char kFormat[] = "swan-flight-log";
constexpr int kVersion = 1;
constexpr char kMetaFile[] = "flight_log.json";
constexpr char kPositionsFile[] = "positions.npy";
constexpr char kAirborneFile[] = "airborne.npy";
// Limits that only corrupt metadata exceeds.
constexpr double kMaxRateHz = 1.0e5;
constexpr int kMaxDrones = 1 << 20;
constexpr int kMaxFrames = 1 << 26;

Error Invalid(std::string message) {
  return Error{ErrorCode::kInvalidArgument, std::move(message)};
}

}  // namespace

FlightLog FlightLog::Make(int frame_count, int drone_count, double rate_hz, double start_time_s) {
  FlightLog log;
  log.rate_hz = rate_hz;
  log.start_time_s = start_time_s;
  log.frame_count = frame_count;
  log.drone_count = drone_count;
  const std::size_t samples = static_cast<std::size_t>(std::max(frame_count, 0)) *
                              static_cast<std::size_t>(std::max(drone_count, 0));
  log.positions_m.assign(samples * 3, 0.0f);
  log.airborne.assign(samples, 0);
  return log;
}

Eigen::Vector3d FlightLog::Position(int frame, int drone) const {
  const std::size_t i = Index(frame, drone) * 3;
  return {positions_m[i], positions_m[i + 1], positions_m[i + 2]};
}

void FlightLog::SetPosition(int frame, int drone, const Eigen::Vector3d& p) {
  const std::size_t i = Index(frame, drone) * 3;
  for (int a = 0; a < 3; ++a)
    positions_m[i + static_cast<std::size_t>(a)] = static_cast<float>(p[a]);
}

double FlightLog::EndTime() const {
  return frame_count > 0 ? TimeOf(frame_count - 1) : start_time_s;
}

Expected<void> FlightLog::Validate() const {
  if (!std::isfinite(rate_hz) || rate_hz <= 0.0) {
    return tl::unexpected(Invalid("the flight log's rate " + std::to_string(rate_hz) +
                                  " Hz is not a positive number"));
  }
  if (!std::isfinite(start_time_s)) {
    return tl::unexpected(Invalid("the flight log's start time is not finite"));
  }
  if (frame_count < 0 || drone_count < 0) {
    return tl::unexpected(Invalid("the flight log has " + std::to_string(frame_count) +
                                  " frames and " + std::to_string(drone_count) +
                                  " drones; counts must not be negative"));
  }
  const std::size_t samples =
      static_cast<std::size_t>(frame_count) * static_cast<std::size_t>(drone_count);
  if (positions_m.size() != samples * 3 || airborne.size() != samples) {
    return tl::unexpected(Invalid("the flight log holds " + std::to_string(positions_m.size()) +
                                  " coordinates and " + std::to_string(airborne.size()) +
                                  " airborne flags for " + std::to_string(samples) +
                                  " samples (frames x drones)"));
  }
  const auto bad = std::find_if(positions_m.begin(), positions_m.end(),
                                [](float v) { return !std::isfinite(v); });
  if (bad != positions_m.end()) {
    const auto sample = static_cast<std::size_t>(bad - positions_m.begin()) / 3;
    return tl::unexpected(Invalid("the flight log's position of drone " +
                                  std::to_string(sample % drone_count) + " at frame " +
                                  std::to_string(sample / drone_count) + " is not finite"));
  }
  for (const auto& [name, value] : {std::pair{"physics_rate_hz", physics_rate_hz},
                                   std::pair{"command_latency_s", command_latency_s},
                                   std::pair{"position_noise_m", position_noise_m},
                                   std::pair{"velocity_noise_mps", velocity_noise_mps}}) {
    if (!std::isfinite(value) || value < 0.0) {
      return tl::unexpected(Invalid(std::string("the flight log's ") + name + " " +
                                    std::to_string(value) + " is negative or not finite"));
    }
  }
  return {};
}

Expected<void> SaveFlightLog(const FlightLog& log, const fs::path& dir, const Progress& progress) {
  if (auto ok = log.Validate(); !ok) {
    return tl::unexpected(
        ok.error().WithContext("cannot save the flight log to '" + dir.string() + "'"));
  }
  const std::int64_t frames = log.frame_count;
  const std::int64_t drones = log.drone_count;
  const NpyArray<float> positions{{frames, drones, 3}, log.positions_m};
  const NpyArray<std::uint8_t> airborne{{frames, drones}, log.airborne};
  const nlohmann::json meta = {{"format", kFormat},
                               {"version", kVersion},
                               {"rate_hz", log.rate_hz},
                               {"start_time_s", log.start_time_s},
                               {"frame_count", log.frame_count},
                               {"drone_count", log.drone_count},
                               {"vehicle_model", log.vehicle_model},
                               {"physics_rate_hz", log.physics_rate_hz},
                               {"command_latency_s", log.command_latency_s},
                               {"position_noise_m", log.position_noise_m},
                               {"velocity_noise_mps", log.velocity_noise_mps},
                               {"seed", log.seed}};
  return internal::RunSteps({
                                [&] { return WriteNpy(dir / kPositionsFile, positions); },
                                [&] { return WriteNpy(dir / kAirborneFile, airborne); },
                                [&] { return internal::WriteJsonFile(dir / kMetaFile, meta); },
                            },
                            progress, "writing the flight log");
}

Expected<FlightLog> LoadFlightLog(const fs::path& dir, const Progress& progress) {
  if (auto ok = internal::RequireDirectory(dir); !ok) return tl::unexpected(ok.error());
  const fs::path meta_file = dir / kMetaFile;
  auto meta = internal::ReadJsonFile(meta_file);
  if (!meta) return tl::unexpected(meta.error());
  internal::JsonReader reader(*meta, meta_file);
  reader.ExpectFormat(kFormat, kVersion);
  FlightLog log;
  log.rate_hz = reader.Double("rate_hz", 0.0, kMaxRateHz);
  log.start_time_s = reader.Double("start_time_s");
  log.frame_count = reader.Int("frame_count", 0, kMaxFrames);
  log.drone_count = reader.Int("drone_count", 0, kMaxDrones);
  log.vehicle_model = reader.String("vehicle_model");
  log.physics_rate_hz = reader.Double("physics_rate_hz", 0.0, kMaxRateHz);
  log.command_latency_s = reader.Double("command_latency_s", 0.0);
  log.position_noise_m = reader.Double("position_noise_m", 0.0);
  log.velocity_noise_mps = reader.Double("velocity_noise_mps", 0.0);
  const nlohmann::json* seed = reader.Member("seed");
  if (seed != nullptr) {
    if (seed->is_number_unsigned()) {
      log.seed = seed->get<std::uint64_t>();
    } else if (seed->is_number_integer() && seed->get<std::int64_t>() >= 0) {
      log.seed = static_cast<std::uint64_t>(seed->get<std::int64_t>());
    } else {
      reader.Fail("\"seed\" is not a non-negative integer");
    }
  }
  if (auto ok = reader.Status(); !ok) return tl::unexpected(ok.error());
  if (auto ok = internal::CheckCancelled(progress); !ok) return tl::unexpected(ok.error());
  const std::int64_t frames = log.frame_count;
  const std::int64_t drones = log.drone_count;
  auto positions = internal::ReadNpyShaped<float>(dir / kPositionsFile, {frames, drones, 3});
  if (!positions) return tl::unexpected(positions.error());
  progress.Report(0.8, "reading the flight log");
  auto airborne = internal::ReadNpyShaped<std::uint8_t>(dir / kAirborneFile, {frames, drones});
  if (!airborne) return tl::unexpected(airborne.error());
  log.positions_m = std::move(positions->data);
  log.airborne = std::move(airborne->data);
  if (auto ok = log.Validate(); !ok) {
    return tl::unexpected(internal::AsCorrupt(dir / kPositionsFile, ok.error()));
  }
  progress.Report(1.0, "flight log loaded");
  return log;
}

}  // namespace swan
