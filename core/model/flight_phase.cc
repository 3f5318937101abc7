#include "core/model/flight_phase.h"

#include <array>
#include <cmath>
#include <string>

namespace swan {
namespace {

constexpr std::array<std::string_view, kFlightPhaseCount> kNames = {"ground", "takeoff", "active",
                                                                    "transition", "landing"};

}  // namespace

std::string_view FlightPhaseName(FlightPhase phase) {
  const auto index = static_cast<std::size_t>(phase);
  return index < kNames.size() ? kNames[index] : "unknown";
}

std::optional<FlightPhase> ParseFlightPhase(std::string_view name) {
  for (std::size_t i = 0; i < kNames.size(); ++i) {
    if (kNames[i] == name) return static_cast<FlightPhase>(i);
  }
  return std::nullopt;
}

Expected<void> ValidatePhaseSpans(const std::vector<PhaseSpan>& spans) {
  for (std::size_t i = 0; i < spans.size(); ++i) {
    const PhaseSpan& s = spans[i];
    const std::string name = "phase span " + std::to_string(i);
    if (!std::isfinite(s.begin_s) || !std::isfinite(s.end_s) || !(s.begin_s < s.end_s)) {
      return MakeError(ErrorCode::kInvalidArgument, name + " [" + std::to_string(s.begin_s) + ", " +
                                                        std::to_string(s.end_s) +
                                                        ") is not a finite, non-empty interval");
    }
    if (static_cast<int>(s.phase) >= kFlightPhaseCount) {
      return MakeError(ErrorCode::kInvalidArgument,
                       name + " has unknown phase " + std::to_string(static_cast<int>(s.phase)));
    }
    if (i > 0 && s.begin_s < spans[i - 1].end_s) {
      return MakeError(
          ErrorCode::kInvalidArgument,
          name + " begins at " + std::to_string(s.begin_s) + " s, before the previous span ends");
    }
  }
  return {};
}

}  // namespace swan
