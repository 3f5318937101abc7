#include "core/segment/metrics.h"

#include <gtest/gtest.h>

#include <opencv2/core.hpp>
#include <opencv2/imgproc.hpp>

namespace swan::segment {
namespace {

constexpr double kExact = 1e-12;

cv::Mat Square(int x, int y, int side) {
  cv::Mat m = cv::Mat::zeros(100, 100, CV_8UC1);
  cv::rectangle(m, cv::Rect(x, y, side, side), cv::Scalar(255), cv::FILLED);
  return m;
}

TEST(MetricsTest, IouOfOverlappingSquaresIsIntersectionOverUnion) {
  // 20x20 squares offset by 10 px in x: intersection 200, union 600.
  EXPECT_NEAR(MaskIou(Square(10, 10, 20), Square(20, 10, 20)), 200.0 / 600.0, kExact);
  EXPECT_NEAR(MaskIou(Square(10, 10, 20), Square(10, 10, 20)), 1.0, kExact);
}

TEST(MetricsTest, EmptyMasksAgreeAndAnEmptyPredictionOfAPresentSubjectScoresZero) {
  const cv::Mat empty = cv::Mat::zeros(100, 100, CV_8UC1);
  EXPECT_EQ(MaskIou(empty, empty), 1.0);
  EXPECT_EQ(BoundaryF(empty, empty, 2.0), 1.0);
  EXPECT_EQ(MaskIou(empty, Square(0, 0, 10)), 0.0);
  EXPECT_EQ(BoundaryF(empty, Square(0, 0, 10), 2.0), 0.0);
}

TEST(MetricsTest, BoundaryFToleratesShiftsWithinTheBandOnly) {
  const cv::Mat truth = Square(30, 30, 40);
  EXPECT_NEAR(BoundaryF(Square(32, 30, 40), truth, 3.0), 1.0, kExact);
  EXPECT_LT(BoundaryF(Square(36, 30, 40), truth, 3.0), 0.8);
}

TEST(MetricsTest, SequenceScoreReportsTheWorstFrame) {
  MaskSequence truth(100, 100);
  MaskSequence predicted(100, 100);
  ASSERT_TRUE(truth.AppendMask(Square(10, 10, 20)));
  ASSERT_TRUE(predicted.AppendMask(Square(10, 10, 20)));
  ASSERT_TRUE(truth.AppendMask(Square(10, 10, 20)));
  ASSERT_TRUE(predicted.AppendMask(Square(20, 10, 20)));
  auto score = ScoreSegmentation(predicted, truth);
  ASSERT_TRUE(score) << score.error().message;
  EXPECT_EQ(score->worst_frame, 1);
  EXPECT_NEAR(score->worst_iou, 200.0 / 600.0, kExact);
  EXPECT_NEAR(score->mean_iou, 0.5 * (1.0 + 200.0 / 600.0), kExact);
  // The per-frame scores, in frame order.
  ASSERT_EQ(score->frame_iou.size(), 2U);
  ASSERT_EQ(score->frame_boundary_f.size(), 2U);
  EXPECT_NEAR(score->frame_iou[0], 1.0, kExact);
  EXPECT_NEAR(score->frame_iou[1], 200.0 / 600.0, kExact);
  EXPECT_NEAR(score->frame_boundary_f[0], 1.0, kExact);
  EXPECT_LT(score->frame_boundary_f[1], 1.0);
  EXPECT_NEAR(score->mean_boundary_f,
              0.5 * (score->frame_boundary_f[0] + score->frame_boundary_f[1]), kExact);
}

TEST(MetricsTest, SequencesOfDifferentLengthCannotBeScored) {
  MaskSequence a(100, 100);
  MaskSequence b(100, 100);
  ASSERT_TRUE(a.AppendMask(Square(10, 10, 20)));
  auto score = ScoreSegmentation(a, b);
  ASSERT_FALSE(score);
  EXPECT_EQ(score.error().code, ErrorCode::kInvalidArgument);
}

}  // namespace
}  // namespace swan::segment
