#include "core/segment/color_model.h"

#include <gtest/gtest.h>

#include <opencv2/core.hpp>
#include <opencv2/imgproc.hpp>

namespace swan::segment {
namespace {

constexpr float kConfident = 0.9F;
constexpr float kUnlikely = 0.1F;

cv::Vec3b Ycc(const cv::Vec3b& bgr) {
  cv::Mat one(1, 1, CV_8UC3, cv::Scalar(bgr[0], bgr[1], bgr[2]));
  cv::Mat out;
  cv::cvtColor(one, out, cv::COLOR_BGR2YCrCb);
  return out.at<cv::Vec3b>(0, 0);
}

cv::Mat ToYcc(const cv::Mat& bgr) {
  cv::Mat out;
  cv::cvtColor(bgr, out, cv::COLOR_BGR2YCrCb);
  return out;
}

TEST(ColorModelTest, BorderColoursAreBackgroundAndUnseenColoursAreForeground) {
  cv::Mat frame(90, 160, CV_8UC3, cv::Scalar(128, 128, 128));
  cv::rectangle(frame, cv::Rect(60, 30, 40, 30), cv::Scalar(30, 30, 220), cv::FILLED);
  ColorModel model{ColorModelParams{}};
  model.LearnBackground(ToYcc(frame), {});
  EXPECT_LT(model.ForegroundProbability(Ycc({128, 128, 128}), 0.5F), kUnlikely);
  EXPECT_GT(model.ForegroundProbability(Ycc({30, 30, 220}), 0.5F), kConfident);
}

TEST(ColorModelTest, RowBandsTellAColourThatIsBackgroundOnlyInOtherRows) {
  // Blue sky above, white ground below: white is background low in the frame, but a white
  // object in the sky is not explained by it.
  cv::Mat frame(120, 160, CV_8UC3, cv::Scalar(230, 160, 90));
  frame.rowRange(60, 120).setTo(cv::Scalar(245, 245, 245));
  ColorModel model{ColorModelParams{}};
  model.LearnBackground(ToYcc(frame), {});
  const cv::Vec3b white = Ycc({245, 245, 245});
  EXPECT_GT(model.ForegroundProbability(white, 0.1F), kConfident);
  EXPECT_LT(model.ForegroundProbability(white, 0.9F), kUnlikely);
}

TEST(ColorModelTest, BackgroundLearnedOverTimeCoversColoursAwayFromTheBorder) {
  cv::Mat frame(90, 160, CV_8UC3, cv::Scalar(128, 128, 128));
  const cv::Vec3b prop(40, 200, 40);
  ColorModel model{ColorModelParams{}};
  model.LearnBackground(ToYcc(frame), {});
  EXPECT_GT(model.ForegroundProbability(Ycc(prop), 0.5F), kConfident);
  cv::Mat with_prop = frame.clone();
  with_prop(cv::Rect(70, 40, 20, 10)).setTo(cv::Scalar(prop[0], prop[1], prop[2]));
  cv::Mat interior = cv::Mat::zeros(frame.size(), CV_8UC1);
  interior(cv::Rect(70, 40, 20, 10)).setTo(255);
  for (int i = 0; i < 5; ++i) {
    model.LearnBackground(ToYcc(with_prop), {});
    model.AddInteriorBackground(ToYcc(with_prop), interior);
  }
  EXPECT_LT(model.ForegroundProbability(Ycc(prop), 0.5F), 0.5F);
}

TEST(ColorModelTest, SubjectColoursRaiseTheProbabilityOfAmbiguousColours) {
  cv::Mat frame(90, 160, CV_8UC3, cv::Scalar(128, 128, 128));
  ColorModel model{ColorModelParams{}};
  model.LearnBackground(ToYcc(frame), {});
  const cv::Vec3b near_grey = Ycc({140, 140, 140});
  const float before = model.ForegroundProbability(near_grey, 0.5F);
  cv::Mat subject_frame(90, 160, CV_8UC3, cv::Scalar(140, 140, 140));
  model.LearnForeground(ToYcc(subject_frame), cv::Mat(90, 160, CV_8UC1, cv::Scalar(255)));
  EXPECT_TRUE(model.HasForegroundModel());
  EXPECT_GT(model.ForegroundProbability(near_grey, 0.5F), before);
}

TEST(ColorHistogramTest, ForgettingLetsANewBackgroundReplaceAnOldOne) {
  ColorHistogram h(16, 32, 1);
  const cv::Vec3b a = Ycc({200, 50, 50});
  const cv::Vec3b b = Ycc({50, 200, 50});
  h.AddColor(a, 1.0);
  h.Update();
  const float a_before = h.Density(a);
  for (int i = 0; i < 10; ++i) {
    h.Scale(0.5);
    h.AddColor(b, 1.0);
  }
  h.Update();
  EXPECT_LT(h.Density(a), 0.01F * a_before);
  EXPECT_GT(h.Density(b), 1.0F);
}

}  // namespace
}  // namespace swan::segment
