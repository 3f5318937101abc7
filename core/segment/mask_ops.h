// Mask clean-up of the classical segmenter: hole filling and the selection of the connected
// components that are the subject. Masks are CV_8UC1, non-zero = subject; results are 0 / 255.
#pragma once

#include <cstdint>
#include <opencv2/core/mat.hpp>
#include <opencv2/core/types.hpp>
#include <vector>

namespace swan::segment {

// Fills the holes of `mask` (background regions not connected, 4-neighbourly, to the image edge)
// that are at most `max_hole_px` pixels, and, when `probability` (CV_32FC1, same size) is given,
// also larger holes whose mean foreground probability is at least 0.5: a gap between an arm and
// the body that shows background stays open, a dark patch on the subject is closed.
[[nodiscard]] cv::Mat FillHoles(const cv::Mat& mask, int max_hole_px,
                                const cv::Mat& probability = {});

struct ComponentSelectionParams {
  // Components smaller than this (pixels) are dropped.
  int min_component_px = 4;
  // With a prediction: a component continues the subject when at least this fraction of its
  // pixels lies on the predicted mask.
  double min_overlap_fraction = 0.15;
  // Without a prediction: components at least this fraction of the best one's score are kept
  // with it (a subject split by a thin occluder).
  double keep_fraction_of_best = 0.35;
};

// The components (8-connected) of `mask` that are the subject. With `predicted` (CV_8UC1: the
// previous mask carried into this frame; empty or all zero when there is none), the components
// that overlap it enough continue the subject; if none does, selection falls back to the rule
// without a prediction: the component with the largest area weighted by closeness to the image
// centre (a Gaussian of the centroid's distance, σ = half the image diagonal), plus those scoring
// at least keep_fraction_of_best of it.
[[nodiscard]] cv::Mat SelectSubjectComponents(const cv::Mat& mask, const cv::Mat& predicted,
                                              const ComponentSelectionParams& params);

// The labels (CV_32S, from cv::connectedComponents) whose `keep` entry is non-zero, as a CV_8UC1
// mask holding that entry (e.g. 255) on their pixels and 0 elsewhere.
[[nodiscard]] cv::Mat MaskOfLabels(const cv::Mat& labels, const std::vector<std::uint8_t>& keep);

// The frame's outer band, where the subject rarely is: 255 outside the middle (1 - 2/6) of each
// side (an inset of 1/6 of the width and of the height), 0 inside. The set's cues (the still
// camera's plate, background_plate.h; the moving camera's set motion, set_motion.h) judge the set
// there.
[[nodiscard]] cv::Rect FrameMiddle(const cv::Size& size);
[[nodiscard]] cv::Mat OuterBand(const cv::Size& size);

// The 4-connected components of `binary` (CV_8UC1, non-zero = in) that reach the frame's top edge
// (kTop) or any of its four edges (kAny), as a CV_8UC1 mask (255 on them, 0 elsewhere).
enum class FrameEdges { kTop, kAny };
[[nodiscard]] cv::Mat ComponentsReachingEdges(const cv::Mat& binary, FrameEdges edges);

// `mask` without its 8-connected components in which the `marked` pixels (CV_8UC1, 0 or 1) make up
// at least `fraction` of the `counted` ones (CV_8UC1, 0 or 1; empty: every pixel of the component
// counts), for components with at least `min_counted` counted pixels. The rest of `mask` as it is.
// With `protect` (CV_8UC1, non-zero = protected; empty: none), the one component with the most
// pixels on it is never dropped when at least half of its pixels are and it has more of them than
// `protect` has outside `mask` (a remnant of a carried mask that this frame's mask mostly lost is
// not protected).
[[nodiscard]] cv::Mat DropComponentsByShare(const cv::Mat& mask, const cv::Mat& marked,
                                            const cv::Mat& counted, double fraction,
                                            int min_counted = 1, const cv::Mat& protect = {});

}  // namespace swan::segment
