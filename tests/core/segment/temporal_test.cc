#include "core/segment/temporal.h"

#include <gtest/gtest.h>

#include <opencv2/core.hpp>
#include <opencv2/imgproc.hpp>

#include "core/common/rng.h"
#include "core/segment/metrics.h"

namespace swan::segment {
namespace {

constexpr double kWarpIouBound = 0.9;

cv::Mat Texture(int width, int height, std::uint64_t seed) {
  Rng rng(seed);
  cv::Mat small(height / 4, width / 4, CV_8UC1);
  for (int r = 0; r < small.rows; ++r) {
    for (int c = 0; c < small.cols; ++c)
      small.at<std::uint8_t>(r, c) = static_cast<std::uint8_t>(rng.NextU64() % 256);
  }
  cv::Mat out;
  cv::resize(small, out, cv::Size(width, height), 0, 0, cv::INTER_CUBIC);
  cv::GaussianBlur(out, out, cv::Size(0, 0), 1.0);
  return out;
}

TEST(TemporalTest, PropagatedMaskFollowsTheImageMotion) {
  const int shift = 4;
  const cv::Mat previous = Texture(160, 96, 3);
  cv::Mat current;
  const cv::Mat translate = (cv::Mat_<double>(2, 3) << 1, 0, shift, 0, 1, 0);
  cv::warpAffine(previous, current, translate, previous.size(), cv::INTER_LINEAR,
                 cv::BORDER_REFLECT);
  cv::Mat previous_mask = cv::Mat::zeros(previous.size(), CV_8UC1);
  cv::rectangle(previous_mask, cv::Rect(50, 30, 40, 30), cv::Scalar(255), cv::FILLED);
  cv::Mat moved_mask = cv::Mat::zeros(previous.size(), CV_8UC1);
  cv::rectangle(moved_mask, cv::Rect(50 + shift, 30, 40, 30), cv::Scalar(255), cv::FILLED);

  cv::Mat soft;
  previous_mask.convertTo(soft, CV_32F, 1.0 / 255.0);
  const cv::Mat warped = WarpWithFlow(soft, BackwardFlow(current, previous));
  const cv::Mat predicted = warped >= 0.5F;
  EXPECT_GT(MaskIou(predicted, moved_mask), kWarpIouBound);
  // Without motion compensation the old mask would fit worse.
  EXPECT_GT(MaskIou(predicted, moved_mask), MaskIou(previous_mask, moved_mask));
}

TEST(TemporalTest, FusionLetsThePropagatedMaskDecideWhereColourIsAmbiguous) {
  cv::Mat color(10, 10, CV_32FC1, cv::Scalar(0.5F));
  cv::Mat propagated = cv::Mat::zeros(10, 10, CV_32FC1);
  propagated(cv::Rect(2, 2, 4, 4)).setTo(1.0F);
  const cv::Mat fused = FuseProbabilities(color, propagated, 1.0);
  EXPECT_GT(fused.at<float>(3, 3), 0.9F);
  EXPECT_LT(fused.at<float>(8, 8), 0.1F);
}

TEST(TemporalTest, ConfidentColourOutweighsAnEquallyConfidentPredictionOnlyWithLessTemporalWeight) {
  const cv::Mat color(1, 1, CV_32FC1, cv::Scalar(0.95F));
  const cv::Mat propagated(1, 1, CV_32FC1, cv::Scalar(0.05F));
  EXPECT_NEAR(FuseProbabilities(color, propagated, 1.0).at<float>(0, 0), 0.5F, 1e-4F);
  EXPECT_GT(FuseProbabilities(color, propagated, 0.5).at<float>(0, 0), 0.5F);
  EXPECT_LT(FuseProbabilities(color, propagated, 2.0).at<float>(0, 0), 0.5F);
}

}  // namespace
}  // namespace swan::segment
