// The set's motion under a moving camera, the classical segmenter's motion cue (classical.h).
//
// A tracking or dolly camera that translates without turning (the studio's tracking camera; a
// drone or a dolly following a subject) moves every point of the still set along a line through
// one image point, the epipole (the focus of expansion, or a direction at infinity for a sideways
// move): the flow at pixel p is s(p) * g(p), with g(p) the direction from the epipole and s(p)
// proportional to the point's inverse depth (parallax). A subject moving on its own breaks this
// in one of two ways: its flow leaves the epipolar line, or its parallax is smaller than the
// farthest set's, i.e. it keeps up with the camera as nothing standing still behind the set
// could (the camera follows the subject, so the subject barely moves in the picture while the set
// slides past). Either is evidence for the subject, whatever the colours; a textured pixel that
// moves like the set at a plausible depth is evidence for the set. Props of every colour are then
// told from the subject by how they move.
//
// The epipole is fitted robustly (RANSAC on pairs of flow lines, then least squares on the
// inliers) to textured pixels that move, so the subject, which barely moves, does not disturb
// it. The farthest set's parallax is a low quantile of the parallax of the textured pixels in the
// frame's outer band. The cue is off (all 0.5) when the set barely moves (a still camera: the
// background plate's case, background_plate.h), when too few textured pixels fit one epipole (a
// turning camera, or too little texture), or when the set is too plain to tell.
#pragma once

#include <cstdint>
#include <opencv2/core/mat.hpp>
#include <string>

namespace swan::segment {

struct SetMotionParams {
  // Pixels whose local structure tensor's smaller eigenvalue (3x3 means of products of per-pixel
  // luma differences, grey levels squared) is at least this are textured: flow is measured there
  // in both directions; elsewhere only across edges, or (plain areas) only interpolated. The same
  // bar says which edges count (their strength along the set's motion) and which pixels are flat
  // (the tensor's trace below it), so lowering it also shrinks the flat pixels' guessed evidence
  // and leaves weakly textured ones unjudged. (At 16 a low-contrast brick wall at the working
  // width was 12-14 % textured, below `min_textured_fraction`, and the cue stayed off on such a
  // set: measured on dancer-cluttered filmed with other props.)
  double texture_strength = 9.0;
  // Correspondences for the fit are taken on a grid of this step (px).
  int sample_step_px = 3;
  // Samples that move less than this (px) carry no direction and are left out of the fit.
  double min_sample_flow_px = 0.75;
  int ransac_iterations = 256;
  // A sample fits the epipole when its flow is within this of the epipolar line (px, plus
  // `residual_flow_fraction` of its flow: flow is less accurate the larger it is).
  double residual_px = 0.6;
  double residual_flow_fraction = 0.12;
  // The cue is used only when at least this share of the moving textured samples fit one epipole
  // and the set moves by at least `min_set_flow_px` (median over the fitted samples).
  double min_inlier_fraction = 0.6;
  double min_set_flow_px = 1.5;
  // At least this share of the frame's outer band must be textured (a plain set is the colour
  // model's case).
  double min_textured_fraction = 0.15;
  // The farthest set's parallax: this quantile of the outer band's textured, fitting pixels.
  double far_quantile = 0.05;
  // A pixel whose parallax is below `subject_parallax_fraction` of the farthest set's moves with
  // the camera (subject); one above `set_parallax_fraction` of it moves like the set; linear
  // between.
  double subject_parallax_fraction = 0.35;
  double set_parallax_fraction = 0.7;
  // Foreground probability of full subject evidence, and of full set evidence (kept apart: moving
  // like the set can be the weaker evidence, since a subject moving along the set's lines looks
  // like set at another depth; symmetric measured best on the studio clips).
  double evidence_probability = 0.9;
  double set_evidence_probability = 0.1;
  // Subject evidence of flat pixels, whose flow DIS only interpolates from their surroundings
  // (0.5: no evidence there; their set evidence is as far below 0.5).
  double untextured_evidence_probability = 0.85;
  // Grey levels (3x3 mean of the absolute difference) beyond which a pixel's flow is not
  // trusted, plus the local gradient (grey levels per px) times this flow error (px).
  double max_photometric_error = 10.0;
  double photometric_flow_tolerance_px = 0.25;
  // A pixel whose flow says subject but may be one period off on a periodic texture (a brick
  // wall near the top of the frame, where DIS's pyramid mixes in the still sky, locks a whole brick
  // against the camera's motion with a perfect match) is not judged: where some displacement the
  // still set could have (along the epipolar line, from `set_parallax_fraction` of the farthest
  // set's parallax to the nearest set's) carries its 3x3 patch within `alias_margin` of the way
  // from the measured flow's error to the error 1 px off it, and that way is at least
  // `alias_min_contrast` grey levels (a weakly structured patch matches anywhere and is left as
  // it is). Negative margin: never. (Measured on bird-flap-cluttered's wall band: the flow there
  // ran -4 px against the wall's +2.4, one 6.5 px brick off. Over 12 moving-camera cluttered
  // studio clips: mean IoU 0.850 -> 0.853 alone, 0.870 with AdmitSubjectMotionComponents, which
  // alone gave 0.850; a margin of 0.5 the same, a contrast bar of 2 / 8 gave 0.871 / 0.862. Without
  // the contrast bar, an absolute margin of 2 grey levels took the evidence off a dancer's plain
  // jeans: 0.74 -> 0.45.)
  double alias_margin = 0.25;
  double alias_min_contrast = 4.0;
  std::uint64_t seed = 1;
};

struct SetMotion {
  // True when the set's motion was recognised and the cue is meaningful.
  bool usable = false;
  // Homogeneous epipole in normalised image coordinates ((x - w/2) / w, (y - h/2) / w, 1).
  cv::Vec3d epipole{0.0, 0.0, 0.0};
  // Share of the moving textured samples fitting the epipole, their median flow (px), the
  // farthest set's parallax (px at the normalised unit of g; 0 when the farthest is at infinity,
  // e.g. a textured sky).
  double inlier_fraction = 0.0;
  double median_set_flow_px = 0.0;
  double far_parallax = 0.0;
  // Why the cue is off, when it is (for diagnostics).
  std::string reason;
  // Per pixel: P(subject | motion), CV_32FC1; 0.5 where there is no evidence.
  cv::Mat foreground_probability;
  // Per pixel: 1 where a judged pixel moves like the set (CV_8UC1): a textured one, or a flat one
  // whose flow DIS interpolates from the set around it; for RemoveSetComponents and
  // AdmitStillSubjectParts.
  cv::Mat moves_like_set;
  // Per pixel: 1 where a pixel's motion was judged at all (CV_8UC1): textured, or flat with the
  // flow DIS interpolates there.
  cv::Mat judged;
};

// Where `gray` (CV_8UC1) is textured, and how much of its outer band is: measured before any flow,
// so that a plain set costs no flow.
struct SetTexture {
  cv::Mat tensor;              // CV_32FC3: the structure tensor (xx, xy, yy)
  cv::Mat textured;            // CV_8UC1, 255 where textured
  double band_fraction = 0.0;  // textured share of the outer band
  [[nodiscard]] bool Enough(const SetMotionParams& params) const {
    return band_fraction >= params.min_textured_fraction;
  }
};
[[nodiscard]] SetTexture MeasureSetTexture(const cv::Mat& gray, const SetMotionParams& params);

// Analyses `flow` (CV_32FC2: the flow of the frame `gray`'s pixels into `other_gray`, another
// frame of the clip in either direction, e.g. BackwardFlow to the previous frame or to the next
// for the first) with `texture` (MeasureSetTexture of `gray`). A pixel whose grey level the flow
// does not carry to `other_gray` (SetMotionParams::max_photometric_error: typically the set next
// to the subject, where flow is smoothed over the motion boundary) is not judged.
[[nodiscard]] SetMotion AnalyseSetMotion(const cv::Mat& gray, const cv::Mat& other_gray,
                                         const SetTexture& texture, const cv::Mat& flow,
                                         const SetMotionParams& params);

// The set motion of one frame measured against a frame on each side of it (the one before and the
// one after, `behind` and `ahead`): where both are usable, the mean of their log-odds per pixel
// (agreeing evidence stays, contradicting evidence cancels, evidence from one side alone counts
// half), moving like the set where both say so, judged where either was; otherwise the usable one
// (`behind` when neither is, with its reason). The two measurements fail apart: flow aliasing on a
// periodic texture and the set hidden or uncovered at the subject's edges differ with the frame
// compared, and the frame behind is also the one the previous mask is carried from, so its
// errors would otherwise enter twice. (Measured over 12 moving-camera cluttered studio clips, the
// three `-cluttered` ones on their own sets and on studio seeds 2, 4 and 5: mean IoU 0.69 ->
// 0.82 against measuring behind alone.) The other fields are `behind`'s, the median set flow
// the mean of both.
[[nodiscard]] SetMotion CombineSetMotions(const SetMotion& behind, const SetMotion& ahead);

// `mask` (CV_8UC1) without the connected components of which at least `fraction` of the judged
// pixels move like the set (and at least `min_judged` pixels were judged): a prop the colour
// model took for the subject. `mask` itself when `motion` is not usable.
// The component that continues the tracked subject (the most pixels on `predicted`, the previous
// mask carried into this frame, and at least half of its own; empty: no prediction) is kept
// whatever its motion: a subject's motion can look like the set's (it moves along the set's lines
// as a nearer still thing would, or stands on a planted foot), and dropping it would lose the
// subject for the frames after (measured on dancer-cluttered).
[[nodiscard]] cv::Mat RemoveSetComponents(const cv::Mat& mask, const SetMotion& motion,
                                          const cv::Mat& predicted = {}, double fraction = 0.7,
                                          int min_judged = 12);

// `mask` without the connected components of which at most `min_share` of the pixels show subject
// evidence (judged, and keeping up with the camera or leaving the set's lines): for a cold start,
// where nothing is carried into the frame, so that the track begins only on something that moves
// as the subject does. Props the colour model takes for the subject whose motion is not judged
// (stripes along the camera's motion) or judged as set noise would otherwise begin it and be
// carried from then on. (Measured with `texture_strength` 9 over 12 moving-camera cluttered
// studio clips: mean IoU of the dancers 0.48 -> 0.57, of the birds 0.28 -> 0.38.) `mask` itself
// when `motion` is not usable.
[[nodiscard]] cv::Mat KeepSubjectMotionComponents(const cv::Mat& mask, const SetMotion& motion,
                                                  double min_share = 0.05);

// The components of `candidates` (CV_8UC1: the frame's mask before component selection) that are
// not on `selected` (the components that continue the subject) but lie near it (their bounding
// box meets the subject's grown by `reach` of its size on each side), have at least `min_px`
// pixels and subject evidence on at least `min_share` of them: a part of the subject that split
// from it, e.g. a bird's wing lost for a few frames in front of a wall, which the carried mask
// no longer covers and so would never come back. Empty (all 0) when `motion` is not usable or
// nothing is selected. (Measured over 12 moving-camera cluttered studio clips, with
// `alias_margin`: mean IoU 0.85 -> 0.87, the birds 0.78 -> 0.83; shares 0.15 to 0.3 and reaches
// 0.25 to 1 within 0.002; a share of 0.5 kept half of bird-flap-cluttered's gain. The segmenter
// admits components of any size: a few pixels of a lost leg are a seed that the next frames grow
// back; on a dancer filmed on another set, mean IoU 0.50 with `min_px` 4 or more, 0.875 with 1.)
[[nodiscard]] cv::Mat AdmitSubjectMotionComponents(const cv::Mat& candidates,
                                                   const cv::Mat& selected, const SetMotion& motion,
                                                   int min_px, double min_share = 0.3,
                                                   double reach = 0.5);

// The parts of the subject that stand still on the set (a planted leg, a foot on the floor): the
// connected components of the pixels whose colour evidence (`color_probability`, CV_32FC1, before
// the set motion is fused in) is at least `min_probability` that touch or overlap `selected` (the
// frame's subject mask), lie within its bounding box grown by `reach` of its size on each side and
// move like the set on at least `min_set_share` of their pixels. A still part moves as the set
// does at its depth, so its motion evidence for the set outweighs its colour in the fused evidence
// and GrabCut cuts it off; the carried mask then loses it and it never comes back (a dancer's jeans
// in front of a floor and a dark wall, lost for the last third of the clip). Requiring set motion
// on the part leaves out what the colour model confuses with the subject but the motion cannot
// judge (a cloud the colour of a white bird against a flat sky). Empty (all 0) when `motion` is
// not usable or nothing is selected. (Measured over 12 moving-camera cluttered studio clips: mean
// IoU 0.870 -> 0.889, the dancers 0.846 -> 0.906, dancer-cluttered 0.739 -> 0.879; over 12 others,
// 9 of them filmed in projects on other sets, 0.834 -> 0.856. Without the set-motion share the
// dancers in two projects fell from 0.88 to 0.38 and 0.53; shares of 0.1 / 0.35 gave 0.890 /
// 0.881.)
[[nodiscard]] cv::Mat AdmitStillSubjectParts(const cv::Mat& color_probability,
                                             const cv::Mat& selected, const SetMotion& motion,
                                             double min_probability = 0.9,
                                             double min_set_share = 0.2, double reach = 0.5);

// The components of `candidates` (CV_8UC1: the frame's mask before component selection) that are
// not on `selected` (the components that continue the subject) but are a part of the subject that
// moved too fast for the flow that carries the mask (a bird's wing flapping from one frame to the
// next: the carried mask lies where the wing was, the candidate where it is, and the selection,
// which keeps what the carried mask overlaps, drops it; the mask then shrinks to the body and the
// wing never comes back): near the subject (their bounding box meets the box of `selected` and of
// `predicted`, the previous mask carried into the frame, grown by `reach` of its size on each
// side), with a mean colour evidence (`color_probability`, CV_32FC1, before the set motion) of at
// least `min_mean_probability`, moving like the set on at most `max_set_share` of their judged
// pixels, and joined to `selected` through pixels whose colour evidence is at least
// `bridge_probability` (or other candidates): the bird between its wing and the rest of the mask
// is such a bridge, the set's wall between the subject and a poster of its colour is not.
// Empty (all 0) when `motion` is not usable or nothing is selected. (Measured over 12
// moving-camera cluttered studio clips: mean IoU 0.889 -> 0.903, the birds 0.827 -> 0.862,
// bird-flap-cluttered 0.841 -> 0.873; over 12 others, 9 of them filmed in projects on other sets,
// 0.856 -> 0.866. Without the bridge a bird filmed in a project took the white stripes of the
// posters next to it and carried them: 0.775 -> 0.559, 0.766 with it; bridges of 0.3 / 0.7 gave
// 0.691 / 0.767 there and 0.872 / 0.865 on bird-flap-cluttered.)
[[nodiscard]] cv::Mat AdmitSubjectColorComponents(
    const cv::Mat& candidates, const cv::Mat& selected, const cv::Mat& predicted,
    const cv::Mat& color_probability, const SetMotion& motion, double min_mean_probability = 0.8,
    double bridge_probability = 0.5, double max_set_share = 0.5, double reach = 0.5);

}  // namespace swan::segment
