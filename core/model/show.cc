#include "core/model/show.h"

#include <cmath>
#include <cstdint>
#include <span>

#include "core/common/hash.h"

namespace swan {

std::string_view ShowPlaneName(ShowPlane plane) {
  return plane == ShowPlane::kHorizontal ? "horizontal" : "vertical";
}

std::optional<ShowPlane> ParseShowPlane(std::string_view name) {
  if (name == "vertical") return ShowPlane::kVertical;
  if (name == "horizontal") return ShowPlane::kHorizontal;
  return std::nullopt;
}

int Show::Degree() const { return drones.empty() ? -1 : drones.front().path.Degree(); }

Expected<void> Show::Validate() const {
  if (!std::isfinite(duration_s) || duration_s < 0.0) {
    return MakeError(ErrorCode::kInvalidArgument,
                     "the show duration " + std::to_string(duration_s) + " s is not valid");
  }
  for (std::size_t d = 0; d < drones.size(); ++d) {
    const std::string drone = "drone " + std::to_string(d);
    if (auto ok = drones[d].Validate(); !ok) return tl::unexpected(ok.error().WithContext(drone));
    if (drones[d].path.Degree() != Degree()) {
      return MakeError(ErrorCode::kInvalidArgument,
                       drone + " has a path of degree " + std::to_string(drones[d].path.Degree()) +
                           " but drone 0 one of degree " + std::to_string(Degree()));
    }
  }
  return {};
}

std::string TrajectoriesHash(const Show& show) {
  Hasher hasher;
  auto update_int = [&](std::int64_t value) { hasher.Update(std::as_bytes(std::span(&value, 1))); };
  update_int(show.DroneCount());
  for (const DroneTrack& drone : show.drones) {
    update_int(drone.path.Degree());
    update_int(static_cast<std::int64_t>(drone.path.Breakpoints().size()));
    hasher.Update(std::as_bytes(drone.path.Breakpoints()));
    hasher.Update(std::as_bytes(drone.path.Coefficients()));
  }
  return hasher.HexDigest();
}

}  // namespace swan
