// The `classical` segmentation backend (DESIGN.md section 1): Video -> MaskSequence without any
// learned model, designed for generated reference videos (diffuse light, uncluttered or textured
// backgrounds, possibly a panning camera).
//
// Per frame, at a working resolution of `work_width_px` (the full-resolution mask is recovered at
// the end):
//   1. Background colours are learned from the frame border (minus where the subject is predicted
//      to touch it) and, over time, from the pixels already judged background; subject colours
//      from the interior of earlier masks and from colour words of the segmentation prompt
//      ("a white horse"). Bayes' rule gives a per-pixel foreground probability (color_model.h).
//      When the clip is from a still camera, a background plate learned over the whole clip
//      (background_plate.h: each pixel's usual colour) adds its evidence in log-odds: differing
//      from the plate is the subject, matching it is the set, however colourful the set is.
//      When the camera moves over a textured set, the set's motion does the same (set_motion.h:
//      the still set moves along the lines of one epipole at a parallax no smaller than the
//      farthest set's; what keeps up with the camera or leaves those lines is the subject), and
//      the part of the plate that still keeps its colour, connected to the top edge, is the sky
//      at infinity (background_plate.h SkyAtInfinity): background where it shows.
//   2. The previous mask is carried into the frame with DIS optical flow and fused with that
//      probability in log-odds where the flow carries the grey levels (temporal.h).
//   3. GrabCut (Rother et al. 2004) refines the fused map: near-certain pixels become hard
//      labels, the rest probable labels; it runs on the bounding box of the plausible subject,
//      its colour mixtures carried from the previous frame.
//   4. Components that show the still camera's plate, or move like the set under a moving camera
//      (except the one continuing the carried mask), are the set and dropped; of the rest, those
//      that continue the subject over time are kept, with those near it that move as the subject
//      does (a wing lost for a few frames, set_motion.h) and the parts joined to it that its
//      colour strongly calls subject but that move like the set (a planted leg, set_motion.h
//      AdmitStillSubjectParts) or that moved too fast for the carried mask but are joined to it
//      by what the colour calls subject (a flapping wing, set_motion.h
//      AdmitSubjectColorComponents); small holes and holes that look like subject are filled
//      (mask_ops.h).
//   5. The mask is smoothed, upsampled, and the boundary band is re-decided at full resolution
//      with the colour models.
// Frames where nothing plausible remains get an empty mask (and a diagnostic); if every frame is
// empty the result is an error.
//
// The pass begins mid-clip (start_fraction; at the first frame under a moving camera over a
// textured set), where the subject is most likely in view, runs forward to the end and then back
// to the first frame, so "previous" is the neighbour in the pass's
// direction; its first restart_frames frames (under a moving camera over a textured set, at least
// moving_restart_fraction of the clip) are segmented again on the way back.
//
// Determinism: frames are processed in a fixed order; GrabCut's k-means is seeded from `seed`, so
// the same video and parameters give the same masks with any thread count.
#pragma once

#include <cstdint>
#include <string>
#include <vector>

#include "core/common/diagnostic.h"
#include "core/common/error.h"
#include "core/common/params.h"
#include "core/common/progress.h"
#include "core/model/mask_sequence.h"
#include "core/model/video.h"
#include "core/segment/color_model.h"
#include "core/segment/mask_ops.h"

namespace swan::segment {

struct ClassicalParams {
  // Width of the working resolution (px); frames narrower than this are processed at full size.
  int work_width_px = 384;
  // Border band taken as background, fraction of the shorter side.
  double border_fraction = 0.04;
  // Fraction of the background / subject colour statistics kept from one frame to the next.
  double color_memory = 0.8;
  // Weight of interior background pixels (outside the dilated mask) relative to the border.
  double interior_background_weight = 0.5;
  // Weight of the propagated previous mask's log-odds against the colour evidence's.
  double temporal_weight = 1.0;
  // Blur of the propagated mask (working px): how far flow errors are forgiven.
  double propagation_blur_px = 1.5;
  // Where the flow does not carry the previous frame's grey levels, the propagated mask says
  // nothing: trusted up to `flow_trust_error` grey levels of mean absolute difference (3x3) after
  // warping, not at all from `flow_distrust_error` on (temporal.h DistrustPropagation).
  double flow_trust_error = 16.0;
  double flow_distrust_error = 40.0;
  // The pass begins at this fraction of the clip, where the subject is most likely in view (a
  // whale breaches, a bird flies in), goes forward to the last frame and then back to the first;
  // under a moving camera over a textured set it begins at the first frame (classical.cc).
  // Its first `restart_frames` frames, segmented before the colour model had learned the
  // subject, are segmented again on the way back (each costs one more frame).
  double start_fraction = 0.5;
  int restart_frames = 8;
  // Under a moving camera over a textured set, where the pass begins at the first frame, at least
  // this fraction of the clip is segmented again on the way back: the backward pass, which starts
  // from everything the forward one learned (colours, a mask that has found the whole subject),
  // recovers parts the forward pass lost, e.g. a dancer's legs that stood still on the floor as
  // the set does. (Measured over 12 moving-camera cluttered studio clips: mean IoU 0.82 with 8
  // frames again, 0.84 with 24, 0.85 with 40 of 81, 0.84 with all of them; each costs one frame.)
  double moving_restart_fraction = 0.5;
  int grabcut_iterations = 2;
  // Fused probability above which a pixel is hard foreground for GrabCut, and below one minus
  // which it is hard background.
  double hard_label_probability = 0.97;
  // Components and subjects smaller than this fraction of the frame are dropped / empty.
  double min_subject_fraction = 0.0004;
  // Holes up to this fraction of the frame are always filled.
  double max_hole_fraction = 0.0015;
  // Weight of the prompt's colour words in the subject model (0: ignore the prompt).
  double prompt_color_weight = 0.5;
  // Weight of the full-resolution colour decision in the boundary band (0: plain upsampling).
  double boundary_color_weight = 0.5;
  // Weight of the still camera's background plate (background_plate.h) in the colour evidence,
  // log-odds relative to the colour model's (0: never use a plate), and its colour tolerance.
  double plate_weight = 1.5;
  int plate_tolerance = 10;
  // Weight of a moving camera's set motion (set_motion.h: what does not move like the still set
  // is the subject), log-odds relative to the colour model's (0: never use it).
  double motion_weight = 3.0;
  std::int64_t seed = 1;

  [[nodiscard]] Expected<void> Validate() const;
};

const ParamTable<ClassicalParams>& ClassicalParamTable();

struct SegmentResult {
  MaskSequence masks;
  Diagnostics diagnostics;
};

// The colours named in `prompt` (words of studio::StudioColorNames(), with their modifiers),
// shaded by the studio's range of diffuse irradiance and converted to 8-bit YCrCb. Empty when
// the prompt names no colour.
[[nodiscard]] std::vector<cv::Vec3b> PromptColors(const std::string& prompt);

// Segments every frame of `video`. `segmentation_prompt` may be empty. Errors: kInvalidArgument
// for an empty video; kInvalidParams (Validate); kInfeasible when every mask is empty (the message
// says what to try); kCancelled.
[[nodiscard]] Expected<SegmentResult> SegmentClassical(const Video& video,
                                                       const ClassicalParams& params,
                                                       const std::string& segmentation_prompt,
                                                       const Progress& progress = {});

// Shared by every backend: adds a diagnostic for each run of empty masks, and fails (kInfeasible,
// naming `backend` and `advice`) when every mask is empty.
[[nodiscard]] Expected<void> CheckEmptyMasks(const MaskSequence& masks, double fps,
                                             const std::string& backend, const std::string& advice,
                                             Diagnostics& diagnostics);

}  // namespace swan::segment
