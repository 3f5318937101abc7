#include "core/segment/metrics.h"

#include <tbb/parallel_for.h>

#include <algorithm>
#include <cmath>
#include <opencv2/core.hpp>
#include <opencv2/imgproc.hpp>
#include <string>
#include <vector>

namespace swan::segment {
namespace {

// Subject pixels that touch a non-subject 4-neighbour or the image edge.
cv::Mat BoundaryOf(const cv::Mat& mask) {
  cv::Mat binary = mask > 0;
  cv::Mat eroded;
  const cv::Mat cross = cv::getStructuringElement(cv::MORPH_CROSS, cv::Size(3, 3));
  cv::erode(binary, eroded, cross, cv::Point(-1, -1), 1, cv::BORDER_CONSTANT, cv::Scalar(0));
  return binary & ~eroded;
}

// Fraction of `boundary`'s pixels within `tolerance_px` of a pixel of `other_boundary`.
double MatchedFraction(const cv::Mat& boundary, const cv::Mat& other_boundary,
                       double tolerance_px) {
  const int count = cv::countNonZero(boundary);
  if (count == 0) return 1.0;
  // Distance to the nearest pixel of `other_boundary`: distanceTransform measures the distance to
  // the nearest zero pixel, so invert.
  cv::Mat distance;
  cv::distanceTransform(other_boundary == 0, distance, cv::DIST_L2, cv::DIST_MASK_PRECISE);
  cv::Mat within = (distance <= tolerance_px) & boundary;
  return static_cast<double>(cv::countNonZero(within)) / count;
}

}  // namespace

double MaskIou(const cv::Mat& predicted, const cv::Mat& truth) {
  const cv::Mat a = predicted > 0;
  const cv::Mat b = truth > 0;
  const int uni = cv::countNonZero(a | b);
  if (uni == 0) return 1.0;
  return static_cast<double>(cv::countNonZero(a & b)) / uni;
}

double BoundaryF(const cv::Mat& predicted, const cv::Mat& truth, double tolerance_px) {
  const cv::Mat pb = BoundaryOf(predicted);
  const cv::Mat tb = BoundaryOf(truth);
  const bool p_empty = cv::countNonZero(pb) == 0;
  const bool t_empty = cv::countNonZero(tb) == 0;
  if (p_empty && t_empty) return 1.0;
  if (p_empty || t_empty) return 0.0;
  const double precision = MatchedFraction(pb, tb, tolerance_px);
  const double recall = MatchedFraction(tb, pb, tolerance_px);
  if (precision + recall <= 0.0) return 0.0;
  return 2.0 * precision * recall / (precision + recall);
}

double DefaultBoundaryTolerancePx(int width, int height) {
  constexpr double kDiagonalFraction = 0.008;
  return std::max(1.0, kDiagonalFraction * std::hypot(width, height));
}

Expected<SegmentationScore> ScoreSegmentation(const MaskSequence& predicted,
                                              const MaskSequence& truth, double tolerance_px) {
  if (predicted.FrameCount() != truth.FrameCount() || predicted.Width() != truth.Width() ||
      predicted.Height() != truth.Height() || truth.FrameCount() == 0) {
    return MakeError(ErrorCode::kInvalidArgument,
                     "cannot score " + std::to_string(predicted.FrameCount()) + " masks of " +
                         std::to_string(predicted.Width()) + "x" +
                         std::to_string(predicted.Height()) + " against " +
                         std::to_string(truth.FrameCount()) + " of " +
                         std::to_string(truth.Width()) + "x" + std::to_string(truth.Height()) +
                         ": sizes and frame counts must match and be non-zero");
  }
  SegmentationScore score;
  score.frame_count = truth.FrameCount();
  score.boundary_tolerance_px =
      tolerance_px > 0.0 ? tolerance_px : DefaultBoundaryTolerancePx(truth.Width(), truth.Height());
  const auto n = static_cast<std::size_t>(score.frame_count);
  std::vector<double> iou(n);
  std::vector<double> bf(n);
  tbb::parallel_for(std::size_t{0}, n, [&](std::size_t i) {
    const int f = static_cast<int>(i);
    iou[i] = MaskIou(predicted.Frame(f), truth.Frame(f));
    bf[i] = BoundaryF(predicted.Frame(f), truth.Frame(f), score.boundary_tolerance_px);
  });
  double iou_sum = 0.0;
  double bf_sum = 0.0;
  score.worst_iou = 2.0;
  for (std::size_t i = 0; i < n; ++i) {
    iou_sum += iou[i];
    bf_sum += bf[i];
    if (iou[i] < score.worst_iou) {
      score.worst_iou = iou[i];
      score.worst_frame = static_cast<int>(i);
    }
    if (predicted.Area(static_cast<int>(i)) == 0) ++score.empty_predicted_frames;
    if (truth.Area(static_cast<int>(i)) == 0) ++score.empty_truth_frames;
  }
  score.mean_iou = iou_sum / static_cast<double>(n);
  score.mean_boundary_f = bf_sum / static_cast<double>(n);
  score.frame_iou = std::move(iou);
  score.frame_boundary_f = std::move(bf);
  return score;
}

}  // namespace swan::segment
