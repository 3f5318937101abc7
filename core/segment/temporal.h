// Temporal consistency: the previous frame's mask carried into the current frame by dense
// optical flow (OpenCV's DIS), and its fusion with the current frame's own evidence.
#pragma once

#include <algorithm>
#include <cmath>
#include <opencv2/core/base.hpp>
#include <opencv2/core/mat.hpp>
#include <opencv2/core/types.hpp>

namespace swan::segment {

// DIS presets: kFast for carrying masks along; kAccurate (DIS "medium": finer scales, more
// iterations) where the flow itself is judged, e.g. the set's motion (set_motion.h), at about
// four times the cost.
enum class FlowQuality { kFast, kAccurate };

// Dense flow from `current` to `previous` (8-bit grayscale, same size): previous(x + flow(x)) ≈
// current(x). CV_32FC2. Deterministic for the same images.
[[nodiscard]] cv::Mat BackwardFlow(const cv::Mat& current_gray, const cv::Mat& previous_gray,
                                   FlowQuality quality = FlowQuality::kFast);

// `previous` (an image of the previous frame's size, e.g. a soft mask in [0, 1] as CV_32FC1, or the
// previous grey frame) moved into the current frame along `backward_flow` (BackwardFlow's output),
// bilinear; outside the previous frame 0 (cv::BORDER_CONSTANT) or its nearest edge pixel
// (cv::BORDER_REPLICATE).
[[nodiscard]] cv::Mat WarpWithFlow(const cv::Mat& previous, const cv::Mat& backward_flow,
                                   cv::BorderTypes border = cv::BORDER_CONSTANT);

// How well `backward_flow` carries `previous_gray` (CV_8UC1) onto `current_gray`: the 3x3 mean of
// |current - previous warped along the flow| (grey levels, CV_32FC1; edge pixels replicated).
[[nodiscard]] cv::Mat PhotometricError(const cv::Mat& current_gray, const cv::Mat& previous_gray,
                                       const cv::Mat& backward_flow);

// Where the flow does not carry the previous frame's grey levels (a wing that swings out faster
// than the flow follows, a part that comes out from behind another) the mask carried along it is
// not evidence. `propagated` (CV_32FC1 in [0, 1]) moves toward 0.5 by the distrust of each pixel:
// none up to `trust_error` grey levels of PhotometricError, full from `distrust_error` on, linear
// between. Requires 0 <= trust_error < distrust_error.
void DistrustPropagation(cv::Mat& propagated, const cv::Mat& photometric_error, double trust_error,
                         double distrust_error);

// Fuses the current frame's foreground probability (CV_32FC1) with the propagated previous mask
// (CV_32FC1 in [0, 1], same size) by adding log-odds: logit(p) = logit(colour) +
// temporal_weight * logit(propagated), each clamped to [kMinProbability, 1 - kMinProbability],
// so neither cue alone is ever certain. Returns CV_32FC1 in (0, 1).
inline constexpr float kMinProbability = 0.02F;
// log(p / (1 - p)) of `p` clamped to [kMinProbability, 1 - kMinProbability].
[[nodiscard]] inline float ClampedLogit(float p) {
  p = std::clamp(p, kMinProbability, 1.0F - kMinProbability);
  return std::log(p / (1.0F - p));
}
[[nodiscard]] cv::Mat FuseProbabilities(const cv::Mat& color_probability, const cv::Mat& propagated,
                                        double temporal_weight);

}  // namespace swan::segment
