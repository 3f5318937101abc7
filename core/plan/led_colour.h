// The LED colour a drone shows for the colour its tracked point has in the video (issue 27,
// "visible lights"): a dark subject would otherwise give near-black LEDs, invisible in the sky.
#pragma once

#include "core/model/led_track.h"

namespace swan::plan {

enum class LedColourMode {
  // The tracked colour, brightened where it is darker than the floor: the largest channel is
  // raised to min_brightness x 255 with the channels' ratios (hue and saturation) kept; black,
  // which has no hue, becomes grey at the floor.
  kTracked,
  // The reference implementation's visualisation: the colour's luminance (0.299 R + 0.587 G +
  // 0.114 B) through the plasma colour map (deep blue at 0, yellow at 1).
  kLuminancePlasma,
};

// min_brightness in [0, 1].
Rgb LedColour(const Rgb& tracked, LedColourMode mode, double min_brightness);

}  // namespace swan::plan
