#include "core/model/vehicle_preset.h"

#include <array>

namespace swan {
namespace {

// The Crazyflie 2.x limits are the SWAN authors' (reference implementation §1.6):
// min_dist_base 0.15 m, max_velocity_base 1.73 m/s, max_acceleration_base 2.83 m/s^2; their
// collision envelope is 1.5 x the base distance (0.225 m). We keep that horizontally and double
// it vertically for downwash (AxSwarm's Crazyflie settings use a z semi-axis 2.7x the xy one;
// a factor 2 keeps a 49-drone show inside the 2 m tall hall). Thrust bounds 0.3 g .. 1.5 g are
// AMSwarm's Crazyflie values (reference §2).
VehiclePreset Crazyflie(std::string name, std::string doc) {
  VehiclePreset p;
  p.name = std::move(name);
  p.doc = std::move(doc);
  p.base_distance_m = 0.15;
  // 0.5 m: vertical neighbours clear the 0.45 m z semi-axis; the closest pairs are separated to
  // 2/3 of it (0.33 m), beyond the 0.225 m horizontal one.
  p.formation_spacing_m = 0.5;
  p.envelope_xy_m = 0.225;
  p.envelope_z_m = 0.45;
  p.max_speed_mps = 1.73;
  p.max_vertical_speed_mps = 1.73;
  p.max_accel_mps2 = 2.83;
  p.min_thrust_mps2 = 0.3 * kGravityMps2;
  p.max_thrust_mps2 = 1.5 * kGravityMps2;
  p.pad_spacing_m = 0.5;
  return p;
}

std::array<VehiclePreset, 3> Presets() {
  VehiclePreset indoor =
      Crazyflie("crazyflie-indoor",
                "Crazyflie 2.x in the paper's 7 x 7 x 2 m hall; horizontal show plane at 1 m");
  indoor.flight_volume_m =
      Eigen::AlignedBox3d(Eigen::Vector3d(-3.5, -3.5, 0.0), Eigen::Vector3d(3.5, 3.5, 2.0));
  indoor.default_plane = ShowPlane::kHorizontal;
  indoor.plane_offset_m = 1.0;
  indoor.bottom_altitude_m = 1.0;

  VehiclePreset sim = Crazyflie(
      "crazyflie-sim",
      "Crazyflie 2.x with a flight volume sized for large simulated shows (the paper's 2000)");
  sim.flight_volume_m = Eigen::AlignedBox3d(Eigen::Vector3d(-100.0, -100.0, 0.0),
                                            Eigen::Vector3d(100.0, 100.0, 80.0));
  sim.default_plane = ShowPlane::kVertical;
  sim.plane_offset_m = 0.0;
  sim.bottom_altitude_m = 2.0;
  sim.pad_spacing_m = 0.5;

  VehiclePreset outdoor;
  outdoor.name = "outdoor";
  outdoor.doc =
      "Outdoor show drones: 3.6 m spacing, 8 m/s horizontal, 3 m/s vertical, 150 m ceiling";
  // The envelope keeps the Crazyflie's 1.5 x base distance; the formation spacing clears its
  // 3 m vertical semi-axis, as the Crazyflie's does.
  outdoor.base_distance_m = 1.2;
  outdoor.formation_spacing_m = 3.6;
  outdoor.envelope_xy_m = 1.8;
  outdoor.envelope_z_m = 3.0;
  outdoor.max_speed_mps = 8.0;
  outdoor.max_vertical_speed_mps = 3.0;
  outdoor.max_accel_mps2 = 4.0;
  outdoor.min_thrust_mps2 = 0.3 * kGravityMps2;
  outdoor.max_thrust_mps2 = 1.5 * kGravityMps2;
  outdoor.flight_volume_m = Eigen::AlignedBox3d(Eigen::Vector3d(-300.0, -300.0, 0.0),
                                                Eigen::Vector3d(300.0, 300.0, 150.0));
  outdoor.default_plane = ShowPlane::kVertical;
  outdoor.plane_offset_m = 0.0;
  outdoor.bottom_altitude_m = 20.0;
  outdoor.pad_spacing_m = 3.0;
  return {indoor, sim, outdoor};
}

}  // namespace

std::vector<std::string> VehiclePresetNames() {
  std::vector<std::string> names;
  for (const auto& p : Presets()) names.push_back(p.name);
  return names;
}

Expected<VehiclePreset> FindVehiclePreset(std::string_view name) {
  for (auto& p : Presets()) {
    if (p.name == name) return p;
  }
  std::string known;
  for (const auto& n : VehiclePresetNames()) known += (known.empty() ? "" : ", ") + n;
  return MakeError(ErrorCode::kInvalidParams,
                   "unknown vehicle preset '" + std::string(name) + "' (known: " + known + ")");
}

}  // namespace swan
