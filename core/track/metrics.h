// Quality metrics of a TrackSet (issue 6), without and with studio ground truth.
//
// Without ground truth (masks only):
//   coverage(t)   fraction of mask pixels whose centre lies within d_cov of an active point of
//                 frame t (distance transform from the points' pixels); mean and minimum over
//                 frames with a non-empty mask;
//   active ratio  |P(t)| / K(t) with K(t) of eq. 4 for the given K_max; mean and minimum;
//   churn         segment terminations before the last frame, per active point per second:
//                 ended / (mean |P(t)| * duration_s);
//   uniformity    coefficient of variation (stddev / mean) of the nearest-neighbour distances of
//                 the active points, per frame, averaged over frames with two or more points.
// With studio surface maps (core/studio/studio_ground_truth.h: part id and (u, v) per pixel):
//   drift         for every segment and frame f at which it is active both at f and at
//                 f + W (W = round(fps), one second): the point's surface sample s = (part, u, v)
//                 at frame f (the pixel under it; skipped when that pixel shows no part) is
//                 looked up in frame f + W's surface map: the pixel of the same part whose (u, v)
//                 is nearest, with u on a circle (the tube's seam wraps). When that nearest
//                 (u, v) is more than max_uv_distance away the material point is hidden at
//                 f + W and the sample is skipped. Drift is the pixel distance between the
//                 point at f + W and that pixel's centre. Median, mean, 90th percentile.
//   part jump     the fraction of segments whose part changes while active: the part under the
//                 point at its first frame on a part is its home part; the segment jumps when
//                 another part is under the point for at least part_jump_min_frames consecutive
//                 frames (shorter runs are a point sitting on a seam between two parts).
#pragma once

#include <nlohmann/json.hpp>
#include <opencv2/core/mat.hpp>
#include <optional>
#include <vector>

#include "core/common/error.h"
#include "core/model/mask_sequence.h"
#include "core/model/track_set.h"

namespace swan::track {

struct TrackMetrics {
  std::vector<double> coverage;  // per frame
  double coverage_mean = 0.0;
  double coverage_min = 0.0;
  double active_ratio_mean = 0.0;
  double active_ratio_min = 0.0;
  double churn_per_point_s = 0.0;
  double uniformity_cv = 0.0;
  int segments = 0;
  double mean_active = 0.0;
  // Ground truth (absent without surface maps).
  std::optional<double> drift_median_px;
  std::optional<double> drift_mean_px;
  std::optional<double> drift_p90_px;
  std::int64_t drift_samples = 0;
  std::optional<double> part_jump_rate;
};

struct MetricsOptions {
  double d_cov_px = 10.0;  // coverage radius (the tracker's d_cov)
  int max_points = 0;      // K_max for the active ratio (0: no active ratio)
  double max_uv_distance = 0.01;
  int part_jump_min_frames = 3;
};

// kInvalidArgument when the masks and the track set disagree in size or frame count.
Expected<TrackMetrics> ComputeTrackMetrics(const TrackSet& tracks, const MaskSequence& masks,
                                           const MetricsOptions& options);

// Adds drift and part jumps from `surface` (CV_16UC3 per frame, as in StudioGroundTruth).
// kInvalidArgument when the maps disagree with the track set in size or count.
Expected<void> AddGroundTruthMetrics(const TrackSet& tracks, const std::vector<cv::Mat>& surface,
                                     const MetricsOptions& options, TrackMetrics& metrics);

// {coverage_mean, coverage_min, active_ratio_mean, ..., drift_median_px (null without truth),
//  coverage: [per frame]} when `per_frame`.
nlohmann::json MetricsToJson(const TrackMetrics& metrics, bool per_frame);

}  // namespace swan::track
