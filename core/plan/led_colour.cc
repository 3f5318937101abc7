#include "core/plan/led_colour.h"

#include <algorithm>
#include <array>
#include <cmath>

namespace swan::plan {
namespace {

std::uint8_t Channel(double v) {
  return static_cast<std::uint8_t>(std::lround(std::clamp(v, 0.0, 255.0)));
}

// Anchors of the plasma colour map at 0, 1/4, 1/2, 3/4 and 1 (its published end and quarter
// colours), interpolated linearly between them.
constexpr std::array<std::array<double, 3>, 5> kPlasma = {
    {{13, 8, 135}, {126, 3, 168}, {204, 71, 120}, {248, 149, 64}, {240, 249, 33}}};

}  // namespace

Rgb LedColour(const Rgb& tracked, LedColourMode mode, double min_brightness) {
  if (mode == LedColourMode::kLuminancePlasma) {
    const double y = (0.299 * tracked[0] + 0.587 * tracked[1] + 0.114 * tracked[2]) / 255.0;
    const double x = std::clamp(y, 0.0, 1.0) * (kPlasma.size() - 1);
    const auto i = std::min(static_cast<std::size_t>(x), kPlasma.size() - 2);
    const double f = x - static_cast<double>(i);
    Rgb out;
    for (std::size_t c = 0; c < 3; ++c) {
      out[c] = Channel(kPlasma[i][c] + f * (kPlasma[i + 1][c] - kPlasma[i][c]));
    }
    return out;
  }
  const double floor = std::clamp(min_brightness, 0.0, 1.0) * 255.0;
  const double value = std::max({tracked[0], tracked[1], tracked[2]});
  if (value >= floor) return tracked;
  if (value <= 0.0) return {Channel(floor), Channel(floor), Channel(floor)};
  const double gain = floor / value;
  return {Channel(tracked[0] * gain), Channel(tracked[1] * gain), Channel(tracked[2] * gain)};
}

}  // namespace swan::plan
