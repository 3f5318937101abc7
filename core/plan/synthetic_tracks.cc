#include "core/plan/synthetic_tracks.h"

#include <algorithm>
#include <cmath>

#include "core/common/rng.h"

namespace swan::plan {

TrackSet MakeSyntheticTracks(const SyntheticTracksOptions& o) {
  TrackSet tracks;
  tracks.width = o.width_px;
  tracks.height = o.height_px;
  tracks.fps = o.fps;
  tracks.frame_count = o.frames;
  Rng rng(o.seed);
  const double golden = M_PI * (3.0 - std::sqrt(5.0));
  const double cx = 0.5 * o.width_px;
  const double cy = 0.5 * o.height_px;
  auto position = [&](int slot, int frame) {
    const double r0 = o.radius_px * std::sqrt((slot + 0.5) / o.points);
    const double breathe = 1.0 + 0.05 * std::sin(2.0 * M_PI * frame / std::max(1, o.frames));
    const double angle = slot * golden + o.turn_per_frame_rad * frame;
    return Eigen::Vector2f(static_cast<float>(cx + r0 * breathe * std::cos(angle)),
                           static_cast<float>(cy + r0 * breathe * std::sin(angle)));
  };
  auto colour = [&](int slot) {
    const double hue = std::fmod(slot * golden, 2.0 * M_PI);
    auto channel = [&](double phase) {
      return static_cast<std::uint8_t>(std::lround(127.5 + 127.5 * std::cos(hue + phase)));
    };
    return std::array<std::uint8_t, 3>{channel(0.0), channel(2.0944), channel(4.1888)};
  };
  auto add = [&](int slot, int begin, int end) {
    if (end - begin < 1) return;
    TrackSegment s;
    s.slot = slot;
    s.start_frame = begin;
    for (int f = begin; f < end; ++f) {
      s.positions_px.push_back(position(slot, f));
      s.colours_rgb.push_back(colour(slot));
    }
    tracks.segments.push_back(std::move(s));
  };
  const int t = o.frames;
  for (int slot = 0; slot < o.points; ++slot) {
    const double u = rng.Uniform01();
    const int a =
        t / 5 + static_cast<int>(rng.UniformInt(static_cast<std::uint64_t>(std::max(1, t / 3))));
    const int gap =
        6 + static_cast<int>(rng.UniformInt(static_cast<std::uint64_t>(std::max(1, t / 4))));
    if (u < o.gap_fraction) {
      add(slot, 0, a);
      add(slot, std::min(t, a + gap), t);
    } else if (u < o.gap_fraction + o.late_fraction) {
      add(slot, std::min(t - 6, a), t);
    } else if (u < o.gap_fraction + o.late_fraction + o.early_fraction) {
      add(slot, 0, std::max(6, t - a));
    } else {
      add(slot, 0, t);
    }
  }
  return tracks;
}

}  // namespace swan::plan
