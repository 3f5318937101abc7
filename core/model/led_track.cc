#include "core/model/led_track.h"

#include <algorithm>
#include <cmath>
#include <string>

namespace swan {

Rgb LedTrack::ColourAt(double t) const {
  if (keyframes.empty()) return {0, 0, 0};
  // The first keyframe after t; the one before it is the last keyframe at or before t.
  const auto next =
      std::upper_bound(keyframes.begin(), keyframes.end(), t,
                       [](double time, const LedKeyframe& k) { return time < k.time_s; });
  if (next == keyframes.begin()) return keyframes.front().rgb;
  if (next == keyframes.end()) return keyframes.back().rgb;
  const LedKeyframe& a = *(next - 1);
  const LedKeyframe& b = *next;
  // b.time_s > t >= a.time_s, so the span is positive.
  const double w = (t - a.time_s) / (b.time_s - a.time_s);
  Rgb rgb{};
  for (std::size_t c = 0; c < 3; ++c) {
    const double v = a.rgb[c] + w * (static_cast<double>(b.rgb[c]) - a.rgb[c]);
    rgb[c] = static_cast<std::uint8_t>(std::clamp(std::lround(v), 0L, 255L));
  }
  return rgb;
}

Expected<void> LedTrack::Validate() const {
  for (std::size_t i = 0; i < keyframes.size(); ++i) {
    if (!std::isfinite(keyframes[i].time_s)) {
      return MakeError(ErrorCode::kInvalidArgument,
                       "LED keyframe " + std::to_string(i) + " has a non-finite time");
    }
    if (i > 0 && keyframes[i].time_s < keyframes[i - 1].time_s) {
      return MakeError(ErrorCode::kInvalidArgument,
                       "LED keyframe " + std::to_string(i) + " at " +
                           std::to_string(keyframes[i].time_s) + " s comes before keyframe " +
                           std::to_string(i - 1) + " at " +
                           std::to_string(keyframes[i - 1].time_s) + " s");
    }
  }
  return {};
}

}  // namespace swan
