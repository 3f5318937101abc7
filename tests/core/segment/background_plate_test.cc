#include "core/segment/background_plate.h"

#include <gtest/gtest.h>

#include <cstdint>
#include <opencv2/core.hpp>
#include <opencv2/imgproc.hpp>
#include <string>
#include <vector>

#include "core/common/rng.h"
#include "core/segment/classical.h"
#include "core/segment/metrics.h"
#include "tests/core/segment/synthetic_clip.h"

namespace swan::segment {
namespace {

constexpr int kWidth = 160;
constexpr int kHeight = 96;
constexpr int kFrames = 24;
// Probabilities the plate must reach where it is sure (full support, clear colour difference).
constexpr float kSureForeground = 0.8F;
constexpr float kSureBackground = 0.2F;

// A colourful cluttered set (BGR): 16 px blocks of blues, purples and reds (green kept low:
// never the subject's yellow) with per-pixel noise.
cv::Mat ClutteredSet(int width, int height, std::uint64_t seed) {
  return testing::BlockTexture(width, height, 16, {0, 0, 0}, {256, 90, 256}, 2, seed);
}

// The subject: a disc moving left to right over the set, and its truth mask.
cv::Point DiscCentre(int t) { return {30 + 4 * t, kHeight / 2}; }
constexpr int kDiscRadius = 14;
const cv::Scalar kDiscColor(40, 200, 230);  // BGR: a yellow subject

cv::Mat ToYcc(const cv::Mat& bgr) {
  cv::Mat ycc;
  cv::cvtColor(bgr, ycc, cv::COLOR_BGR2YCrCb);
  return ycc;
}

// Still camera: the set stays, the disc moves. Panning: the set slides 3 px per frame under a
// disc the camera follows.
std::vector<cv::Mat> StillClip(const cv::Mat& set) {
  std::vector<cv::Mat> frames;
  for (int t = 0; t < kFrames; ++t) {
    cv::Mat f = set.clone();
    cv::circle(f, DiscCentre(t), kDiscRadius, kDiscColor, cv::FILLED);
    frames.push_back(f);
  }
  return frames;
}

std::vector<cv::Mat> PanningClip(const cv::Mat& wide_set) {
  std::vector<cv::Mat> frames;
  for (int t = 0; t < kFrames; ++t) {
    cv::Mat f = wide_set(cv::Rect(3 * t, 0, kWidth, kHeight)).clone();
    cv::circle(f, cv::Point(kWidth / 2, kHeight / 2), kDiscRadius, kDiscColor, cv::FILLED);
    frames.push_back(f);
  }
  return frames;
}

std::vector<cv::Mat> ToYcc(const std::vector<cv::Mat>& bgr) {
  std::vector<cv::Mat> out;
  for (const auto& f : bgr) out.push_back(ToYcc(f));
  return out;
}

TEST(BackgroundPlateTest, AStillCameraGivesTheSetBehindTheMovingSubject) {
  const cv::Mat set = ClutteredSet(kWidth, kHeight, 3);
  const PlateParams params;
  const BackgroundPlate plate = LearnBackgroundPlate(ToYcc(StillClip(set)), params);
  ASSERT_TRUE(plate.usable) << "textured " << plate.textured_band_fraction << ", stable "
                            << plate.stable_textured_fraction;
  EXPECT_GE(plate.stable_textured_fraction, 0.95);
  // Every pixel the disc crossed shows the set in the plate (the disc covers any pixel for at
  // most 8 of the 24 frames).
  const cv::Mat set_ycc = ToYcc(set);
  int wrong = 0;
  for (int r = 0; r < kHeight; ++r) {
    for (int c = 0; c < kWidth; ++c) {
      if (PlateColorDistance(plate.color.at<cv::Vec3b>(r, c), set_ycc.at<cv::Vec3b>(r, c),
                             params.shadow_luma_weight) > params.tolerance) {
        ++wrong;
      }
    }
  }
  EXPECT_EQ(wrong, 0);
  // In a later frame: the disc is foreground, the set (however colourful) background.
  const int t = 15;
  const cv::Mat frame = ToYcc(StillClip(set)[t]);
  const cv::Mat p = PlateForegroundProbability(plate, frame, params);
  EXPECT_GE(p.at<float>(DiscCentre(t)), kSureForeground);
  EXPECT_LE(p.at<float>(cv::Point(kWidth - 10, 10)), kSureBackground);
  EXPECT_LE(p.at<float>(cv::Point(10, kHeight - 10)), kSureBackground);
}

TEST(BackgroundPlateTest, APanningCameraIsRecognisedAndGivesNoEvidence) {
  const cv::Mat wide = ClutteredSet(kWidth + 3 * kFrames, kHeight, 5);
  const PlateParams params;
  const BackgroundPlate plate = LearnBackgroundPlate(ToYcc(PanningClip(wide)), params);
  // The followed disc is the most stable thing in the picture: a plate would call it the set.
  EXPECT_FALSE(plate.usable);
  EXPECT_LT(plate.stable_textured_fraction, params.min_stable_textured_fraction);
  const cv::Mat p = PlateForegroundProbability(plate, ToYcc(PanningClip(wide)[10]), params);
  double lo = 0.0;
  double hi = 0.0;
  cv::minMaxLoc(p, &lo, &hi);
  EXPECT_EQ(lo, 0.5);
  EXPECT_EQ(hi, 0.5);
}

// A panning camera under a sky at infinity: the top rows (a pale sky with a fixed cloud texture)
// keep their pixels while the set below slides 3 px per frame; the followed disc keeps its flat
// colour at the picture's middle, the other stable thing in the picture.
std::vector<cv::Mat> PanningUnderSky(const cv::Mat& wide_set, const cv::Mat& sky) {
  std::vector<cv::Mat> frames = PanningClip(wide_set);
  for (cv::Mat& f : frames) sky.copyTo(f(cv::Rect(0, 0, kWidth, sky.rows)));
  return frames;
}

TEST(BackgroundPlateTest, TheSkyAtInfinityIsWhatKeepsItsColourUnderAMovingCameraFromTheTopEdge) {
  constexpr int kSkyRows = 24;
  const cv::Mat wide = ClutteredSet(kWidth + 3 * kFrames, kHeight, 5);
  const cv::Mat sky = testing::BlockTexture(kWidth, kSkyRows, 8, {190, 160, 140}, {60, 90, 110}, 2,
                                            9);  // pale blue and white
  const PlateParams params;
  const auto frames = PanningUnderSky(wide, sky);
  const BackgroundPlate plate = LearnBackgroundPlate(ToYcc(frames), params);
  ASSERT_FALSE(plate.usable);  // a moving camera
  const cv::Mat found = SkyAtInfinity(plate, params);
  ASSERT_EQ(found.size(), cv::Size(kWidth, kHeight));
  // Every sky pixel, and nothing of the sliding set or of the followed disc (stable, but not
  // connected to the top edge).
  EXPECT_EQ(cv::countNonZero(found(cv::Rect(0, 0, kWidth, kSkyRows))), kWidth * kSkyRows);
  EXPECT_EQ(cv::countNonZero(found(cv::Rect(0, kSkyRows, kWidth, kHeight - kSkyRows))), 0);
  EXPECT_EQ(found.at<std::uint8_t>(kHeight / 2, kWidth / 2), 0);

  // In a frame: background evidence where the sky shows, none where a bird flies in front of it
  // or below it.
  cv::Mat frame = frames[10].clone();
  const cv::Rect bird(60, 6, 20, 8);
  frame(bird).setTo(cv::Scalar(30, 30, 30));
  const cv::Mat p = SkyForegroundProbability(plate, found, ToYcc(frame), params);
  EXPECT_LE(p.at<float>(cv::Point(10, 10)), kSureBackground);
  EXPECT_LE(p.at<float>(cv::Point(kWidth - 10, kSkyRows - 2)), kSureBackground);
  EXPECT_EQ(p.at<float>(cv::Point(bird.x + 10, bird.y + 4)), 0.5F);
  EXPECT_EQ(p.at<float>(cv::Point(kWidth / 2, kHeight / 2)), 0.5F);
  EXPECT_EQ(p.at<float>(cv::Point(10, kHeight - 10)), 0.5F);
}

TEST(BackgroundPlateTest, NoSkyReachesTheTopEdgeWhenTheWholeSetMoves) {
  const cv::Mat wide = ClutteredSet(kWidth + 3 * kFrames, kHeight, 5);
  const PlateParams params;
  const BackgroundPlate plate = LearnBackgroundPlate(ToYcc(PanningClip(wide)), params);
  const cv::Mat found = SkyAtInfinity(plate, params);
  EXPECT_EQ(cv::countNonZero(found), 0);  // the followed disc is stable, but inside the picture
  const cv::Mat p = SkyForegroundProbability(plate, found, ToYcc(PanningClip(wide)[4]), params);
  double lo = 0.0;
  double hi = 0.0;
  cv::minMaxLoc(p, &lo, &hi);
  EXPECT_EQ(lo, 0.5);
  EXPECT_EQ(hi, 0.5);
  EXPECT_TRUE(SkyAtInfinity(BackgroundPlate{}, params).empty());
}

TEST(BackgroundPlateTest, APlainSetNeedsNoPlate) {
  const cv::Mat plain(kHeight, kWidth, CV_8UC3, cv::Scalar(200, 170, 150));
  const BackgroundPlate plate = LearnBackgroundPlate(ToYcc(StillClip(plain)), PlateParams{});
  EXPECT_FALSE(plate.usable);
  EXPECT_LT(plate.textured_band_fraction, PlateParams{}.min_textured_band_fraction);
}

TEST(BackgroundPlateTest, TooFewFramesGiveAnUnusablePlate) {
  const cv::Mat set = ClutteredSet(kWidth, kHeight, 3);
  auto frames = ToYcc(StillClip(set));
  frames.resize(2);
  EXPECT_FALSE(LearnBackgroundPlate(frames, PlateParams{}).usable);
}

TEST(BackgroundPlateTest, ADarkerShadowOfTheSetMatchesItButAChangeOfColourDoesNot) {
  const PlateParams params;
  const cv::Vec3b plate_color(120, 150, 110);
  EXPECT_LE(PlateColorDistance(cv::Vec3b(100, 150, 110), plate_color, params.shadow_luma_weight),
            params.tolerance);  // 20 darker: a soft shadow
  EXPECT_GT(PlateColorDistance(cv::Vec3b(140, 150, 110), plate_color, params.shadow_luma_weight),
            params.tolerance);  // 20 brighter
  EXPECT_GT(PlateColorDistance(cv::Vec3b(120, 170, 110), plate_color, params.shadow_luma_weight),
            params.tolerance);  // another hue
}

TEST(BackgroundPlateTest, ComponentsShowingThePlateAreRemovedAndTheMovingSubjectKept) {
  const cv::Mat set = ClutteredSet(kWidth, kHeight, 3);
  const PlateParams params;
  const auto frames = StillClip(set);
  const BackgroundPlate plate = LearnBackgroundPlate(ToYcc(frames), params);
  ASSERT_TRUE(plate.usable);
  const int t = 12;
  cv::Mat mask = cv::Mat::zeros(kHeight, kWidth, CV_8UC1);
  cv::circle(mask, DiscCentre(t), kDiscRadius, cv::Scalar(255), cv::FILLED);
  const cv::Rect prop(kWidth - 40, 8, 24, 20);  // a block of the set the colour model took
  mask(prop).setTo(255);
  const cv::Mat kept = RemoveStaticComponents(mask, plate, ToYcc(frames[t]), params);
  EXPECT_EQ(cv::countNonZero(kept(prop)), 0);
  EXPECT_EQ(cv::countNonZero(kept), cv::countNonZero(mask) - prop.area());
}

// The classical backend on the still cluttered clip: the plate makes it find the disc; without
// it, the colour model alone cannot tell the disc from the blocks of the set (measured: mean IoU
// 0.084 without, 0.339 with). Not yet good: the mask keeps a halo of the set along the disc's
// path, whose pixels the disc covers for a third of the clip (support 0.67, below
// static_pixel_support, which must stay high for a subject that lingers, like the whale).
TEST(BackgroundPlateTest, TheClassicalBackendFindsASubjectOverAStillClutteredSet) {
  constexpr double kMinMeanIou = 0.3;
  constexpr double kMinGainOverColourAlone = 3.0;
  const cv::Mat set = ClutteredSet(kWidth, kHeight, 3);
  Video video(kWidth, kHeight, 16.0);
  MaskSequence truth(kWidth, kHeight);
  for (int t = 0; t < kFrames; ++t) {
    cv::Mat f = set.clone();
    cv::circle(f, DiscCentre(t), kDiscRadius, kDiscColor, cv::FILLED);
    ASSERT_TRUE(video.AppendFrame(f));
    cv::Mat m = cv::Mat::zeros(kHeight, kWidth, CV_8UC1);
    cv::circle(m, DiscCentre(t), kDiscRadius, cv::Scalar(255), cv::FILLED);
    ASSERT_TRUE(truth.AppendMask(m));
  }
  ClassicalParams with_plate;
  auto result = SegmentClassical(video, with_plate, "");
  ASSERT_TRUE(result) << result.error().message;
  const auto scores = ScoreSegmentation(result->masks, truth);
  ASSERT_TRUE(scores) << scores.error().message;
  EXPECT_GE(scores->mean_iou, kMinMeanIou);
  bool said = false;
  for (const auto& d : result->diagnostics) {
    said |= d.code == "segment.background-plate" && d.message.rfind("still camera", 0) == 0;
  }
  EXPECT_TRUE(said);

  ClassicalParams without_plate;
  without_plate.plate_weight = 0.0;
  auto plain = SegmentClassical(video, without_plate, "");
  const double without = plain ? ScoreSegmentation(plain->masks, truth)->mean_iou : 0.0;
  EXPECT_GT(scores->mean_iou, kMinGainOverColourAlone * without)
      << "without the plate: " << without;
}

}  // namespace
}  // namespace swan::segment
