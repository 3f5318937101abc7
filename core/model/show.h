// A drone show: one DroneTrack per drone over show time [0, duration_s], flown by vehicles of one
// preset, with the formation drawn in one plane of the world (DESIGN.md §5). ShowPlan (the
// unconstrained reference) and SafeShow (the filtered, flyable show) both hold one.
#pragma once

#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include "core/common/error.h"
#include "core/model/drone_track.h"

namespace swan {

// Where the video's image lies in the world: kVertical maps image right to +x and image up to +z,
// facing the audience at negative y; kHorizontal maps image right to +x and image up to +y at a
// fixed altitude, seen from above.
enum class ShowPlane { kVertical, kHorizontal };

// "vertical", "horizontal".
std::string_view ShowPlaneName(ShowPlane plane);
std::optional<ShowPlane> ParseShowPlane(std::string_view name);

struct Show {
  std::vector<DroneTrack> drones;
  double duration_s = 0.0;
  // Name of the vehicle preset whose limits the show is planned for, e.g. "crazyflie-indoor".
  std::string vehicle_preset;
  ShowPlane plane = ShowPlane::kVertical;

  [[nodiscard]] int DroneCount() const { return static_cast<int>(drones.size()); }
  // The polynomial degree all drone paths share; -1 without drones.
  [[nodiscard]] int Degree() const;

  // kInvalidArgument naming the drone and the fault: a duration that is negative or not finite,
  // an invalid DroneTrack, or paths of different degrees.
  [[nodiscard]] Expected<void> Validate() const;
};

// A digest (32 hex digits) of every drone's path (degree, breakpoints, coefficients, in drone
// order): equal exactly when the trajectories are bit-identical. LEDs and phases are not covered.
std::string TrajectoriesHash(const Show& show);

}  // namespace swan
