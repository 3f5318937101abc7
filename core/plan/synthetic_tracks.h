// Synthetic TrackSets for tests and `swan bench plan`: a rotating, gently breathing sunflower disk
// of points, some of which vanish for a while (their slot is split into two segments), appear
// late or leave early, so the planner sees segments that start and end.
#pragma once

#include <cstdint>

#include "core/model/track_set.h"

namespace swan::plan {

struct SyntheticTracksOptions {
  int points = 100;  // logical slots
  int frames = 81;
  int width_px = 1280;
  int height_px = 720;
  double fps = 16.0;
  double radius_px = 300.0;  // disk radius
  double turn_per_frame_rad = 0.01;
  double gap_fraction = 0.1;     // slots that vanish for a while (two segments)
  double late_fraction = 0.05;   // slots that appear after the start
  double early_fraction = 0.05;  // slots that leave before the end
  std::uint64_t seed = 1;
};

// Deterministic for the same options. Slots are numbered 0..points-1.
TrackSet MakeSyntheticTracks(const SyntheticTracksOptions& options);

}  // namespace swan::plan
