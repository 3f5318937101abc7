// Two repairs of the formation before it is timed and allocated (issue 27):
//  - SplitGlitches: a tracked point that jumps in one frame while its neighbours do not (a
//    tracking glitch) would set the pace of the whole show; its segment is cut at the jump, and
//    pieces shorter than the planner's minimum are dropped.
//  - SeparateClosePairs: the formation is scaled so that its *typical* spacing meets the target;
//    the few pairs that this leaves closer than the separation distance are pushed apart in
//    metric space, frame by frame, so the safety filter does not have to deviate for them.
#pragma once

#include <Eigen/Core>
#include <vector>

#include "core/model/track_set.h"
#include "core/plan/show_planner.h"

namespace swan::plan {

struct GlitchParams {
  // A step is a glitch when the point's displacement in one frame differs from the median of
  // its neighbours' by more than `spacing_factor` x the formation's median spacing ...
  double spacing_factor = 1.0;
  // ... and by more than `spread_factor` x the neighbours' own median deviation from it.
  double spread_factor = 4.0;
  int neighbours = 8;  // nearest active points compared with
  int min_segment_frames = 5;
};

// Cuts `segments` (fitted to `tracks`' raw positions) at every glitch step and refits the pieces.
// `spacing_px`: the formation's median nearest-neighbour distance (pixels). Deterministic.
std::vector<FormationSegment> SplitGlitches(std::vector<FormationSegment> segments,
                                            const TrackSet& tracks, double spacing_px,
                                            const GlitchParams& params, GlitchSummary* report);

// Pushes apart, at every video frame, the active points closer than the ellipse with semi-axes
// `radii_px` (image x, image y) in the normalised metric ||diag(1/rx, 1/ry) d|| (Jacobi
// iterations, each pair moved symmetrically), then refits the moved segments' splines through
// the corrected frames. `metres_per_pixel` converts the largest move for the report.
// Deterministic.
void SeparateClosePairs(std::vector<FormationSegment>& segments, const Eigen::Vector2d& radii_px,
                        double metres_per_pixel, SeparationSummary* report);

}  // namespace swan::plan
