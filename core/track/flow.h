// The flow estimator psi_T of Algorithm 1: moves points from one video frame to the next.
//
// The paper uses CoTracker3; here three classical estimators stand behind one interface:
//   dis   (default) dense DIS optical flow (OpenCV video module): one forward and one backward
//         field per frame pair, sampled bilinearly at the points;
//   pyrlk sparse pyramidal Lucas-Kanade at the points, forward and backward;
//   rlof  sparse robust local optical flow (OpenCV contrib optflow), forward and backward.
// Every estimator runs a forward-backward consistency check: a point p goes to q = p + F(p), q
// goes back to p' = q + B(q), and the point is flagged occluded when (Sundaram et al., ECCV 2010)
//   |p' - p|^2 > fb_relative * (|F(p)|^2 + |B(q)|^2) + fb_absolute_px2,
// or when the sparse estimator reports no match.
#pragma once

#include <memory>
#include <vector>

#include "core/common/error.h"
#include "core/model/video.h"
#include "core/track/point_ops.h"

namespace swan::track {

enum class FlowMethod { kDis, kPyrLk, kRlof };

// OpenCV's DIS presets, and kFine: kMedium refined down to the full resolution (the presets stop
// at half resolution). On the whale-breach studio clip (1280x720, 16 fps), DIS chained over 1 s
// from a grid of body pixels that pass the forward-backward check ends a median 2.5 px from the
// true projection with kMedium and 1.1 px with kFine; the smooth, weakly textured body is where
// the half-resolution search loses precision.
enum class DisPreset { kUltrafast, kFast, kMedium, kFine };

// The preset's parameter name (track.flow.dis_preset): ultrafast, fast, medium or fine.
const char* DisPresetName(DisPreset preset);

struct FlowParams {
  FlowMethod method = FlowMethod::kDis;
  DisPreset dis_preset = DisPreset::kFine;
  // Sparse estimators: window side and pyramid levels.
  int window_px = 21;
  int pyramid_levels = 3;
  // Forward-backward check (see above). Sundaram et al. use 0.01 and 0.5; the stricter values
  // end more segments at self-occlusions before they slide onto the occluding limb: on the
  // horse-gallop studio clip (640x360, 24 frames, 500 points) the part-jump rate fell from 2.8 %
  // to 1.4 % while churn rose from 2.1 to 2.8 terminations per point per second.
  double fb_relative = 0.005;
  double fb_absolute_px2 = 0.25;

  [[nodiscard]] Expected<void> Validate() const;
};

// The result for one point.
struct FlowPoint {
  Point position;         // in the next frame, pixels (clamped to the image)
  bool occluded = false;  // failed the forward-backward check
};

class FlowEstimator {
 public:
  virtual ~FlowEstimator() = default;
  // Moves `points` (in frame `frame`) to frame `frame + 1`; 0 <= frame < frame count - 1. Dense
  // estimators compute the pair's fields once and reuse them for further calls on the same pair.
  virtual Expected<std::vector<FlowPoint>> Advance(int frame, const Points& points) = 0;
};

// An estimator over `video` (kept by reference: it must outlive the estimator).
// kInvalidParams if `params` fails Validate().
Expected<std::unique_ptr<FlowEstimator>> MakeFlowEstimator(const Video& video,
                                                           const FlowParams& params);

}  // namespace swan::track
