// Everything one drone does in a show: its trajectory, its LED programme, its flight phases and
// its ground pad. Times are show time in seconds, positions world metres (DESIGN.md §5).
#pragma once

#include <Eigen/Core>
#include <vector>

#include "core/common/error.h"
#include "core/model/flight_phase.h"
#include "core/model/led_track.h"
#include "core/model/piecewise_polynomial.h"

namespace swan {

struct DroneTrack {
  PiecewisePolynomial path;
  LedTrack leds;
  // Sorted, non-overlapping spans; times not covered by any span are kGround.
  std::vector<PhaseSpan> phases;
  // Where the drone takes off and lands, on z = 0.
  Eigen::Vector3d pad_m = Eigen::Vector3d::Zero();

  // The phase of the span containing t (binary search); kGround outside every span.
  [[nodiscard]] FlightPhase PhaseAt(double t) const;

  // kInvalidArgument naming the fault in the path, the LED track, the phases (non-finite, empty
  // or reversed spans, overlaps, unknown phase values) or a non-finite pad.
  [[nodiscard]] Expected<void> Validate() const;
};

}  // namespace swan
