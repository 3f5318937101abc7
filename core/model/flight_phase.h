// What a drone is doing during a span of show time.
#pragma once

#include <cstdint>
#include <optional>
#include <string_view>
#include <vector>

#include "core/common/error.h"

namespace swan {

// The numeric values are stored in artifacts (phase_kinds.npy): never renumber.
enum class FlightPhase : std::uint8_t {
  kGround = 0,      // on its pad, motors off
  kTakeoff = 1,     // rising from the pad to its first formation position
  kActive = 2,      // flying a formation trajectory with its LEDs showing the subject
  kTransition = 3,  // between formation slots, e.g. a spare drone taking over a slot
  kLanding = 4,     // returning to its pad
};

inline constexpr int kFlightPhaseCount = 5;

// "ground", "takeoff", "active", "transition", "landing".
std::string_view FlightPhaseName(FlightPhase phase);
// The inverse of FlightPhaseName; nullopt for an unknown name.
std::optional<FlightPhase> ParseFlightPhase(std::string_view name);

// The phase over show time [begin_s, end_s).
struct PhaseSpan {
  double begin_s = 0.0;
  double end_s = 0.0;
  FlightPhase phase = FlightPhase::kGround;
};

// kInvalidArgument naming the span at fault: spans must be finite, non-empty ([begin, end) with
// begin < end), of a known phase, sorted and non-overlapping.
Expected<void> ValidatePhaseSpans(const std::vector<PhaseSpan>& spans);

}  // namespace swan
