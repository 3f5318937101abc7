#include "core/model/drone_track.h"

#include <algorithm>

namespace swan {

FlightPhase DroneTrack::PhaseAt(double t) const {
  // The last span beginning at or before t is the only one that can contain it.
  const auto next =
      std::upper_bound(phases.begin(), phases.end(), t,
                       [](double time, const PhaseSpan& s) { return time < s.begin_s; });
  if (next == phases.begin()) return FlightPhase::kGround;
  const PhaseSpan& span = *(next - 1);
  return t < span.end_s ? span.phase : FlightPhase::kGround;
}

Expected<void> DroneTrack::Validate() const {
  if (auto ok = path.Validate(); !ok) return ok;
  if (auto ok = leds.Validate(); !ok) return ok;
  if (auto ok = ValidatePhaseSpans(phases); !ok) return ok;
  if (!pad_m.allFinite())
    return MakeError(ErrorCode::kInvalidArgument, "the pad position is not finite");
  return {};
}

}  // namespace swan
