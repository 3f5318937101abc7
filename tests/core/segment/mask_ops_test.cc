#include "core/segment/mask_ops.h"

#include <gtest/gtest.h>

#include <opencv2/core.hpp>
#include <opencv2/imgproc.hpp>

namespace swan::segment {
namespace {

TEST(ComponentSelectionTest, KeepsTheComponentThatContinuesThePredictedSubject) {
  cv::Mat mask = cv::Mat::zeros(100, 160, CV_8UC1);
  cv::rectangle(mask, cv::Rect(10, 10, 20, 20), cv::Scalar(255), cv::FILLED);  // the subject
  cv::rectangle(mask, cv::Rect(70, 30, 50, 50), cv::Scalar(255), cv::FILLED);  // larger clutter
  cv::Mat predicted = cv::Mat::zeros(mask.size(), CV_8UC1);
  cv::rectangle(predicted, cv::Rect(12, 12, 20, 20), cv::Scalar(255), cv::FILLED);
  const cv::Mat kept = SelectSubjectComponents(mask, predicted, ComponentSelectionParams{});
  EXPECT_EQ(kept.at<std::uint8_t>(20, 20), 255);
  EXPECT_EQ(kept.at<std::uint8_t>(50, 90), 0);
}

TEST(ComponentSelectionTest, WithoutPredictionKeepsTheLargestCentralComponentAndDropsSpecks) {
  cv::Mat mask = cv::Mat::zeros(100, 160, CV_8UC1);
  cv::rectangle(mask, cv::Rect(60, 30, 40, 40), cv::Scalar(255), cv::FILLED);
  cv::rectangle(mask, cv::Rect(0, 0, 6, 6), cv::Scalar(255), cv::FILLED);
  mask.at<std::uint8_t>(90, 150) = 255;
  const cv::Mat kept = SelectSubjectComponents(mask, {}, ComponentSelectionParams{});
  EXPECT_EQ(cv::countNonZero(kept), 40 * 40);
}

TEST(ComponentSelectionTest, FallsBackToTheRuleWithoutPredictionWhenNothingOverlaps) {
  cv::Mat mask = cv::Mat::zeros(100, 160, CV_8UC1);
  cv::rectangle(mask, cv::Rect(60, 30, 40, 40), cv::Scalar(255), cv::FILLED);
  cv::Mat predicted = cv::Mat::zeros(mask.size(), CV_8UC1);
  cv::rectangle(predicted, cv::Rect(0, 80, 10, 10), cv::Scalar(255), cv::FILLED);
  EXPECT_EQ(cv::countNonZero(SelectSubjectComponents(mask, predicted, ComponentSelectionParams{})),
            40 * 40);
}

TEST(FillHolesTest, FillsSmallHolesAndHolesThatLookLikeSubjectButKeepsBackgroundGaps) {
  cv::Mat mask = cv::Mat::zeros(100, 160, CV_8UC1);
  cv::rectangle(mask, cv::Rect(20, 20, 120, 60), cv::Scalar(255), cv::FILLED);
  mask(cv::Rect(30, 30, 3, 3)).setTo(0);     // a small hole
  mask(cv::Rect(50, 30, 20, 20)).setTo(0);   // a large hole that looks like subject
  mask(cv::Rect(100, 30, 20, 20)).setTo(0);  // a large hole showing background
  cv::Mat probability(mask.size(), CV_32FC1, cv::Scalar(0.05F));
  probability(cv::Rect(50, 30, 20, 20)).setTo(0.9F);
  const cv::Mat filled = FillHoles(mask, 20, probability);
  EXPECT_EQ(filled.at<std::uint8_t>(31, 31), 255);
  EXPECT_EQ(filled.at<std::uint8_t>(40, 60), 255);
  EXPECT_EQ(filled.at<std::uint8_t>(40, 110), 0);
}

TEST(FillHolesTest, RegionsOpenToTheImageEdgeAreNotHoles) {
  cv::Mat mask(50, 50, CV_8UC1, cv::Scalar(255));
  mask(cv::Rect(0, 20, 25, 10)).setTo(0);  // a notch reaching the left edge
  const cv::Mat filled = FillHoles(mask, 10000);
  EXPECT_EQ(filled.at<std::uint8_t>(25, 5), 0);
}

}  // namespace
}  // namespace swan::segment
