// Segmentation quality against a reference (studio ground truth): region overlap (IoU) and
// boundary accuracy (the boundary F-measure of Martin et al. / DAVIS, with a tolerance band).
//
// Masks are CV_8UC1, non-zero = subject. Conventions for empty masks: two empty masks agree
// perfectly (IoU 1, boundary F 1); an empty mask against a non-empty one scores 0.
#pragma once

#include <opencv2/core/mat.hpp>
#include <vector>

#include "core/common/error.h"
#include "core/model/mask_sequence.h"

namespace swan::segment {

// |A ∩ B| / |A ∪ B|; 1 when both are empty. Masks must have the same size.
[[nodiscard]] double MaskIou(const cv::Mat& predicted, const cv::Mat& truth);

// The boundary F-measure: boundary pixels of each mask (subject pixels with a 4-neighbour outside
// the subject or on the image edge) count as matched when a boundary pixel of the other mask lies
// within `tolerance_px` (Euclidean); precision = matched predicted / predicted boundary pixels,
// recall = matched true / true boundary pixels, F = 2PR / (P + R). 1 when both masks are empty,
// 0 when exactly one is.
[[nodiscard]] double BoundaryF(const cv::Mat& predicted, const cv::Mat& truth, double tolerance_px);

// The boundary tolerance used by `swan eval segment`: 0.8 % of the image diagonal, as in the
// DAVIS benchmark (about 12 px at 1280x720, 3 px at 320x180).
[[nodiscard]] double DefaultBoundaryTolerancePx(int width, int height);

struct SegmentationScore {
  int frame_count = 0;
  double mean_iou = 0.0;
  double worst_iou = 0.0;
  int worst_frame = 0;
  double mean_boundary_f = 0.0;
  double boundary_tolerance_px = 0.0;
  int empty_predicted_frames = 0;  // frames the prediction left empty
  int empty_truth_frames = 0;      // frames without the subject in the truth
  // Per frame, in frame order: IoU and boundary F (where a clip fails, not only how much).
  std::vector<double> frame_iou;
  std::vector<double> frame_boundary_f;
};

// Scores every frame of `predicted` against `truth`. kInvalidArgument unless both have the same
// size and frame count (and at least one frame). `tolerance_px` <= 0 selects
// DefaultBoundaryTolerancePx.
[[nodiscard]] Expected<SegmentationScore> ScoreSegmentation(const MaskSequence& predicted,
                                                            const MaskSequence& truth,
                                                            double tolerance_px = 0.0);

}  // namespace swan::segment
