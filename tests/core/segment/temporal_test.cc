#include "core/segment/temporal.h"

#include <gtest/gtest.h>

#include <opencv2/core.hpp>
#include <opencv2/imgproc.hpp>

#include "core/common/rng.h"
#include "core/segment/metrics.h"

namespace swan::segment {
namespace {

constexpr double kWarpIouBound = 0.9;
// Distrust of the propagated mask (classical defaults): trusted up to 16 grey levels of flow
// error, not at all from 40.
constexpr double kTrustError = 16.0;
constexpr double kDistrustError = 40.0;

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

// `image` panned `shift` px to the right (reflected at the edge).
cv::Mat Panned(const cv::Mat& image, int shift) {
  cv::Mat out;
  const cv::Mat translate = (cv::Mat_<double>(2, 3) << 1, 0, shift, 0, 1, 0);
  cv::warpAffine(image, out, translate, image.size(), cv::INTER_LINEAR, cv::BORDER_REFLECT);
  return out;
}

TEST(TemporalTest, PropagatedMaskFollowsTheImageMotion) {
  const int shift = 4;
  const cv::Mat previous = Texture(160, 96, 3);
  const cv::Mat current = Panned(previous, shift);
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

TEST(TemporalTest, PropagationIsDistrustedWhereTheFlowDoesNotCarryTheGreyLevels) {
  // A textured set pans 3 px; a bright part (a wing swinging out) appears where the previous
  // frame showed the set, so the previous mask says "set" there, wrongly.
  const cv::Mat previous = Texture(160, 96, 5);
  cv::Mat current = Panned(previous, 3);
  const cv::Rect wing(60, 30, 24, 16);
  current(wing).setTo(cv::Scalar(255));
  cv::Mat previous_mask = cv::Mat::zeros(previous.size(), CV_32FC1);
  previous_mask(cv::Rect(20, 20, 30, 50)).setTo(1.0F);

  const cv::Mat flow = BackwardFlow(current, previous);
  const cv::Mat error = PhotometricError(current, previous, flow);
  cv::Mat carried = WarpWithFlow(previous_mask, flow);
  const cv::Mat before = carried.clone();
  DistrustPropagation(carried, error, kTrustError, kDistrustError);

  // Inside the new part the carried "set" says (almost) nothing.
  const cv::Rect inside(wing.x + 4, wing.y + 4, wing.width - 8, wing.height - 8);
  EXPECT_GT(cv::mean(carried(inside))[0], 0.4);
  EXPECT_LT(cv::mean(before(inside))[0], 0.05);
  // Where the flow carries the set, the carried mask is kept: the subject inside, the set around.
  const cv::Rect subject(26, 26, 18, 38);
  const cv::Rect set(100, 60, 40, 25);
  EXPECT_GT(cv::mean(carried(subject))[0], 0.95);
  EXPECT_LT(cv::mean(carried(set))[0], 0.05);
  EXPECT_LT(cv::mean(error(set))[0], kTrustError);
}

TEST(TemporalTest, DistrustMovesToOneHalfLinearlyBetweenTheTwoErrors) {
  cv::Mat carried(1, 4, CV_32FC1, cv::Scalar(1.0F));
  const cv::Mat error = (cv::Mat_<float>(1, 4) << 10.0F, 16.0F, 28.0F, 50.0F);
  DistrustPropagation(carried, error, kTrustError, kDistrustError);
  EXPECT_FLOAT_EQ(carried.at<float>(0, 0), 1.0F);
  EXPECT_FLOAT_EQ(carried.at<float>(0, 1), 1.0F);
  EXPECT_FLOAT_EQ(carried.at<float>(0, 2), 0.75F);
  EXPECT_FLOAT_EQ(carried.at<float>(0, 3), 0.5F);
}

}  // namespace
}  // namespace swan::segment
