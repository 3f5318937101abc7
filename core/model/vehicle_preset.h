// Vehicle presets (DESIGN.md §5): the limits a show is planned, filtered, simulated and exported
// for. A Show names its preset (Show::vehicle_preset); every stage after planning looks the
// limits up here by that name, so one table holds them.
#pragma once

#include <Eigen/Geometry>
#include <string>
#include <string_view>
#include <vector>

#include "core/common/error.h"
#include "core/model/show.h"

namespace swan {

struct VehiclePreset {
  std::string name;
  std::string doc;
  // The minimum centre-to-centre distance the vehicle needs in formation (the paper's base
  // distance, "min_dist_base"); the planner spaces segments at a multiple of it.
  double base_distance_m = 0.0;
  // The formation's median nearest-neighbour distance the planner scales to by default
  // (plan.target_spacing_m): wide enough that a typical vertical neighbour clears the
  // downwash-stretched envelope.
  double formation_spacing_m = 0.0;
  // Collision envelope: an axis-aligned ellipsoid around a drone with these semi-axes, in metres.
  // Two drones i, j are clear when ||diag(1/xy, 1/xy, 1/z) (p_i - p_j)|| >= 1 (the normalised
  // envelope distance of SafetyCertificate). The z semi-axis is larger for downwash.
  double envelope_xy_m = 0.0;
  double envelope_z_m = 0.0;
  // Speed limits: the norm of the velocity, and separately the |vertical| component.
  double max_speed_mps = 0.0;
  double max_vertical_speed_mps = 0.0;
  // Acceleration limit on ||a|| (m/s^2), and the specific-thrust bounds f_min <= ||a + g e_z||
  // <= f_max (m/s^2) of the paper's eq. 16g.
  double max_accel_mps2 = 0.0;
  double min_thrust_mps2 = 0.0;
  double max_thrust_mps2 = 0.0;
  // The geofence: every position of every drone stays inside, pads included (z = 0 is ground).
  Eigen::AlignedBox3d flight_volume_m;
  // The show plane this preset draws formations in by default, and where: for kVertical the
  // plane y = plane_offset_m with the image bottom at bottom_altitude_m; for kHorizontal the
  // plane z = plane_offset_m.
  ShowPlane default_plane = ShowPlane::kVertical;
  double plane_offset_m = 0.0;
  double bottom_altitude_m = 0.0;
  // Spacing of the takeoff/landing pad grid on z = 0.
  double pad_spacing_m = 0.0;

  // Semi-axes as a vector (xy, xy, z).
  [[nodiscard]] Eigen::Vector3d Envelope() const {
    return {envelope_xy_m, envelope_xy_m, envelope_z_m};
  }
};

inline constexpr double kGravityMps2 = 9.81;

// "crazyflie-indoor", "crazyflie-sim", "outdoor", in that order.
std::vector<std::string> VehiclePresetNames();

// kInvalidParams naming the unknown preset and listing the known ones.
Expected<VehiclePreset> FindVehiclePreset(std::string_view name);

}  // namespace swan
