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

TEST(DropComponentsByShareTest, DropsMarkedComponentsCountingOnlyTheCountedPixels) {
  cv::Mat mask = cv::Mat::zeros(60, 120, CV_8UC1);
  cv::rectangle(mask, cv::Rect(5, 5, 20, 20), cv::Scalar(255), cv::FILLED);   // A: all marked
  cv::rectangle(mask, cv::Rect(40, 5, 20, 20), cv::Scalar(255), cv::FILLED);  // B: half marked
  cv::rectangle(mask, cv::Rect(80, 5, 4, 4), cv::Scalar(255), cv::FILLED);    // C: too few counted
  cv::Mat marked = cv::Mat::zeros(mask.size(), CV_8UC1);
  marked(cv::Rect(5, 5, 20, 20)).setTo(1);
  marked(cv::Rect(40, 5, 20, 10)).setTo(1);
  marked(cv::Rect(80, 5, 4, 4)).setTo(1);
  // Every pixel counts: A (400 of 400) goes, B (200 of 400) stays at a share of 0.7.
  cv::Mat out = DropComponentsByShare(mask, marked, {}, 0.7, 20);
  EXPECT_EQ(out.at<std::uint8_t>(15, 15), 0);
  EXPECT_EQ(out.at<std::uint8_t>(15, 50), 255);
  EXPECT_EQ(out.at<std::uint8_t>(6, 81), 255);  // 16 counted pixels < 20
  // Only B's marked half counts: it is all marked, so it goes too.
  cv::Mat counted = marked.clone();
  out = DropComponentsByShare(mask, marked, counted, 0.7, 20);
  EXPECT_EQ(out.at<std::uint8_t>(15, 50), 0);
}

TEST(DropComponentsByShareTest, KeepsTheComponentMostlyOnTheProtectedPixels) {
  cv::Mat mask = cv::Mat::zeros(60, 120, CV_8UC1);
  cv::rectangle(mask, cv::Rect(5, 5, 20, 20), cv::Scalar(255), cv::FILLED);   // A
  cv::rectangle(mask, cv::Rect(40, 5, 20, 20), cv::Scalar(255), cv::FILLED);  // B
  cv::Mat marked = cv::Mat::zeros(mask.size(), CV_8UC1);
  mask.copyTo(marked);
  marked /= 255;  // both move like the set
  cv::Mat protect = cv::Mat::zeros(mask.size(), CV_8UC1);
  protect(cv::Rect(5, 5, 20, 14)).setTo(255);  // 70 % of A
  protect(cv::Rect(40, 5, 20, 4)).setTo(255);  // 20 % of B
  cv::Mat out = DropComponentsByShare(mask, marked, {}, 0.7, 1, protect);
  EXPECT_EQ(cv::countNonZero(out), 400);  // A kept whole, B dropped
  EXPECT_EQ(out.at<std::uint8_t>(22, 15), 255);
  EXPECT_EQ(out.at<std::uint8_t>(15, 50), 0);
  // Only the one component with the most protected pixels, and only when at least half of it is.
  protect.setTo(0);
  protect(cv::Rect(5, 5, 20, 8)).setTo(255);    // 40 % of A
  protect(cv::Rect(40, 5, 20, 12)).setTo(255);  // 60 % of B
  out = DropComponentsByShare(mask, marked, {}, 0.7, 1, protect);
  EXPECT_EQ(out.at<std::uint8_t>(15, 15), 0);
  EXPECT_EQ(out.at<std::uint8_t>(15, 50), 255);
  protect(cv::Rect(40, 5, 20, 12)).setTo(0);
  out = DropComponentsByShare(mask, marked, {}, 0.7, 1, protect);
  EXPECT_EQ(cv::countNonZero(out), 0);  // A is the most protected but only 40 % of it
  // A on 70 % of it, but the protected pixels outside the mask (a carried mask this frame mostly
  // lost) are more: not protected.
  protect.setTo(0);
  protect(cv::Rect(5, 5, 20, 14)).setTo(255);   // 280 px of A
  protect(cv::Rect(70, 5, 40, 10)).setTo(255);  // 400 px outside the mask
  out = DropComponentsByShare(mask, marked, {}, 0.7, 1, protect);
  EXPECT_EQ(cv::countNonZero(out), 0);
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

namespace swan::segment {
namespace {

TEST(ComponentsReachingEdgesTest, KeepsTheComponentsAtTheChosenEdges) {
  cv::Mat binary = cv::Mat::zeros(40, 60, CV_8UC1);
  binary(cv::Rect(10, 0, 8, 5)).setTo(255);   // at the top edge
  binary(cv::Rect(0, 20, 6, 6)).setTo(255);   // at the left edge
  binary(cv::Rect(30, 35, 8, 5)).setTo(255);  // at the bottom edge
  binary(cv::Rect(25, 15, 8, 8)).setTo(255);  // inside
  binary(cv::Rect(34, 22, 2, 2)).setTo(255);  // touches the inside one only diagonally
  binary(cv::Rect(35, 24, 4, 4)).setTo(255);
  const cv::Mat top = ComponentsReachingEdges(binary, FrameEdges::kTop);
  EXPECT_EQ(cv::countNonZero(top), 8 * 5);
  EXPECT_EQ(top.at<std::uint8_t>(2, 12), 255);
  const cv::Mat any = ComponentsReachingEdges(binary, FrameEdges::kAny);
  EXPECT_EQ(cv::countNonZero(any), 8 * 5 + 6 * 6 + 8 * 5);
  EXPECT_EQ(any.at<std::uint8_t>(18, 28), 0);
  EXPECT_EQ(
      cv::countNonZero(ComponentsReachingEdges(cv::Mat::zeros(5, 5, CV_8UC1), FrameEdges::kAny)),
      0);
}

}  // namespace
}  // namespace swan::segment
