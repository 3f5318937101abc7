// The adaptive point tracker: the paper's Algorithm 1 ("Trajectory Extraction") over a flow
// estimator psi_T (core/track/flow.h), and the persistent-points baseline on the same psi_T.
//
// Inputs: a Video and its MaskSequence (same size and frame count; non-zero = subject). Output: a
// TrackSet of trajectory segments (eq. 1) in pixels (core/model/track_set.h), each with a colour
// per frame: the average of the video's subject pixels in a disk of radius
// colour_radius_factor * l_rho around the point.
//
// Algorithm (the symbols of the paper's "Point Tracking" section):
//   K(t) = ceil(K_max * A(t) / A_max)                             target count, eq. 4
//   l_rho: mean nearest-neighbour distance of a K-means CVT of K_max points on the frame of
//          largest mask area; d_crowd = crowd_factor * l_rho, d_cov = coverage_factor * l_rho,
//          r_repel = repel_radius_factor * l_rho.
//   init:  K-means CVT of K(0) points over the first mask (furthest point seeds, then Lloyd).
//   outer: every horizon step, psi_T predicts the points' raw trajectories over the horizon;
//   inner: per frame, the overdamped force field of eq. 5 moves each point,
//            dx/ds = w_track (x_hat - x) + w_repel F_repel + w_bound F_bound,
//          integrated over force_time units of pseudo-time in force_substeps steps: the spring
//          term exactly (exponential decay towards x_hat), the others by explicit Euler. The
//          integration starts at x_hat (force_from_target), so a point no other force acts on
//          lands exactly on its flow target and the others settle near the balance of the
//          forces around it. (Started at x(tau), the spring leaves exp(-w_track * force_time),
//          0.8 %, of every step behind, and that lag accumulates along the path: 1.5 px median
//          over 1 s on whale-breach at 1280x720; the authors' single unit RK4 step leaves 45 %);
//          then occluded points (failed forward-backward check), outliers (eq. 6: more than
//          outlier_margin_px outside the mask) and overcrowded points (eq. 7, greedy maximum
//          independent set, also at crowd_substeps interpolated sub-steps) are culled, and their
//          segments end;
//   insert: at the end of each outer step, while fewer than K(t) points are active, eq. 8 picks
//          new points in the uncovered mask by furthest point sampling with early stop, then
//          K-means with the existing points fixed relaxes them into the gaps.
//
// Tuned values: the fields documented "-1: tuned" take, when left at -1, the authors' Bayesian-
// optimised value for the drone count nearest to max_points among 50, 250, 500, 1000, 2000
// (swan-reference-implementation.md section 1.5), pixel lengths scaled to the video's width.
// Any value >= 0 is used as given.
//
// Determinism: the same inputs and seed give bit-identical output with any number of TBB threads.
// Errors: kInvalidParams for invalid params; kInvalidArgument for masks that do not match the
// video or are all empty, or an empty video; kCancelled; kInternal if OpenCV fails.
#pragma once

#include <cstdint>
#include <vector>

#include "core/common/diagnostic.h"
#include "core/common/error.h"
#include "core/common/params.h"
#include "core/common/progress.h"
#include "core/model/mask_sequence.h"
#include "core/model/track_set.h"
#include "core/model/video.h"
#include "core/track/flow.h"

namespace swan::track {

// Sentinel of the tuned fields.
inline constexpr double kTuned = -1.0;

struct TrackParams {
  // K_max, the maximum number of simultaneously active points (> 0 for TrackPoints; the stage
  // maps 0 to the project's drone count).
  int max_points = 0;
  // h: frames psi_T sees per call, the start frame included; the outer loop advances h - 1 frames
  // (the authors' max_horizon_length; 2 = one new frame per iteration, insertion every frame).
  int horizon_frames = 2;
  double track_weight = kTuned;         // w_track of eq. 5
  double repel_weight = kTuned;         // w_repel of eq. 5
  double boundary_weight = kTuned;      // w_bound of eq. 5
  // r_repel / l_rho. Not the authors' 1.5 (kTuned selects it): their optimiser scored coverage
  // and churn only, and at 1.5 every point is under repulsion (CVT neighbours sit about l_rho
  // apart), so any unevenness in density (a subject emerging from water, rotating, new points)
  // keeps the whole set sliding over the surface, and since psi_T starts each frame from the
  // pushed positions the slide accumulates. At 0.75 only pairs well inside the normal spacing
  // push. whale-breach, 500 points, 1280x720x81 with ground-truth flow: median 1 s drift 5.6 px
  // at 1.5, 2.0 px at 0.75, 0.03 px without repulsion and boundary forces.
  double repel_radius_factor = 0.75;
  double boundary_margin_px = kTuned;   // F_bound acts within this distance of the boundary
  double crowd_factor = kTuned;         // alpha_crowd = d_crowd / l_rho
  double coverage_factor = kTuned;      // alpha_cov = d_cov / l_rho
  double outlier_margin_px = 5.0;       // d_outlier of eq. 6
  double force_time = 6.0;              // pseudo-time of the force integration per frame
  // Start the integration at x_hat rather than at x(tau) (see above).
  bool force_from_target = true;
  int force_substeps = 8;
  int crowd_substeps = 4;     // interpolated sub-steps checked for crowding (alpha = 0.2 ... 0.8)
  bool cull_occluded = true;  // end segments whose point fails the forward-backward check
  int kmeans_samples_per_point = 50;  // K-means subsample density (0: every mask pixel)
  int kmeans_iterations = 30;
  int insertion_kmeans_iterations = 30;
  double colour_radius_factor = 0.5;  // colour disk radius / l_rho
  FlowParams flow;
  // Seeds the initial sampling and the tie-breaks (the stage uses the project's seed).
  std::int64_t seed = 1;

  [[nodiscard]] Expected<void> Validate() const;
};

// The stage's parameter table ("track" group); flow fields are prefixed "flow_".
const ParamTable<TrackParams>& TrackParamTable();

// The frame width the authors tuned on (Wan 2.2's 1280x720 output).
inline constexpr int kTunedWidthPx = 1280;

// `params` with every tuned field left at kTuned replaced by the authors' value for the drone
// count nearest to `max_points`; the tuned pixel length (boundary_margin_px) is scaled by
// width_px / kTunedWidthPx, so a smaller video gets the same margin relative to the subject.
[[nodiscard]] TrackParams ResolveTunedParams(const TrackParams& params, int max_points,
                                             int width_px = kTunedWidthPx);

struct TrackTimings {
  double init_s = 0.0;       // l_rho and the initial CVT
  double flow_s = 0.0;       // psi_T
  double forces_s = 0.0;     // eq. 5 integration
  double culling_s = 0.0;    // SDF, outliers, overcrowding
  double insertion_s = 0.0;  // eq. 8 and the constrained K-means
  double colour_s = 0.0;     // per-frame colours
  double total_s = 0.0;
};

struct TrackStats {
  TrackParams resolved;  // the parameters actually used (tuned fields filled in)
  double l_rho_px = 0.0;
  double d_crowd_px = 0.0;
  double d_cov_px = 0.0;
  double r_repel_px = 0.0;
  std::vector<int> target_count;  // K(t) per frame
  std::vector<int> active_count;  // |P(t)| per frame
  std::int64_t culled_crowd = 0;
  std::int64_t culled_outlier = 0;
  std::int64_t culled_occluded = 0;
  std::int64_t inserted = 0;
  // 1 - (achieved . predicted) / |predicted|^2 of the per-frame displacement, averaged over points
  // that psi_T moved by more than 0.5 px: how far the force field lags the flow target.
  double tracking_lag = 0.0;
  // Wall-clock time per step. Measured, so not deterministic; never part of the artifact.
  TrackTimings timings;
};

struct TrackResult {
  TrackSet tracks;
  TrackStats stats;
  Diagnostics diagnostics;
};

Expected<TrackResult> TrackPoints(const Video& video, const MaskSequence& masks,
                                  const TrackParams& params, const Progress& progress = {});
// The same over a caller's psi_T (params.flow is then unused), e.g. a ground-truth flow that
// isolates the force field's effect; `flow` must move points over `video`'s frames.
Expected<TrackResult> TrackPoints(const Video& video, const MaskSequence& masks,
                                  const TrackParams& params, FlowEstimator& flow,
                                  const Progress& progress = {});

// The baseline: the same initial CVT on frame 0 (K(0) points; on the first frame with a
// non-empty mask when the subject enters later), advected by psi_T alone, never terminated or
// inserted; one segment per point from that frame to the end of the clip.
Expected<TrackResult> TrackPersistent(const Video& video, const MaskSequence& masks,
                                      const TrackParams& params, const Progress& progress = {});
Expected<TrackResult> TrackPersistent(const Video& video, const MaskSequence& masks,
                                      const TrackParams& params, FlowEstimator& flow,
                                      const Progress& progress = {});

}  // namespace swan::track
