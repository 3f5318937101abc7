// A drone's LED colour over show time: keyframes of 8-bit RGB colour at times in seconds,
// linearly interpolated in between and held before the first and after the last keyframe. Two
// keyframes at the same time make an instantaneous change. No keyframes: the LEDs are off.
#pragma once

#include <array>
#include <cstdint>
#include <vector>

#include "core/common/error.h"

namespace swan {

using Rgb = std::array<std::uint8_t, 3>;

struct LedKeyframe {
  double time_s = 0.0;
  Rgb rgb = {0, 0, 0};
};

struct LedTrack {
  // Times non-decreasing.
  std::vector<LedKeyframe> keyframes;

  // The colour at time t: interpolated per channel and rounded to the nearest integer; at a time
  // with several keyframes, the last of them. Black when there are no keyframes.
  [[nodiscard]] Rgb ColourAt(double t) const;

  // kInvalidArgument if a time is not finite or times decrease.
  [[nodiscard]] Expected<void> Validate() const;
};

}  // namespace swan
