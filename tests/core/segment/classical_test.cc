#include "core/segment/classical.h"

#include <gtest/gtest.h>

#include <opencv2/core.hpp>

#include "core/segment/metrics.h"
#include "tests/core/segment/synthetic_clip.h"

namespace swan::segment {
namespace {

// The generated clip is easier than a studio clip (flat colours on a gradient), so the bound is
// above the 0.92 target for plain backgrounds.
constexpr double kMeanIouBound = 0.93;
constexpr double kWorstIouBound = 0.85;
constexpr int kAbsentFrames = 3;

TEST(ClassicalSegmenterTest, SegmentsAGeneratedClipWithHighIou) {
  const auto clip = testing::MakeSyntheticClip(320, 180, 10, 0);
  auto result = SegmentClassical(clip.video, ClassicalParams{}, "");
  ASSERT_TRUE(result) << result.error().message;
  ASSERT_EQ(result->masks.FrameCount(), clip.video.FrameCount());
  auto score = ScoreSegmentation(result->masks, clip.truth);
  ASSERT_TRUE(score);
  EXPECT_GE(score->mean_iou, kMeanIouBound);
  EXPECT_GE(score->worst_iou, kWorstIouBound);
}

TEST(ClassicalSegmenterTest, FramesWithoutTheSubjectGetEmptyMasksAndADiagnostic) {
  const auto clip = testing::MakeSyntheticClip(320, 180, 8, kAbsentFrames);
  auto result = SegmentClassical(clip.video, ClassicalParams{}, "");
  ASSERT_TRUE(result) << result.error().message;
  for (int t = 0; t < kAbsentFrames; ++t) EXPECT_EQ(result->masks.Area(t), 0) << "frame " << t;
  for (int t = kAbsentFrames; t < clip.video.FrameCount(); ++t) {
    EXPECT_GT(MaskIou(result->masks.Frame(t), clip.truth.Frame(t)), kWorstIouBound)
        << "frame " << t;
  }
  bool reported = false;
  for (const auto& d : result->diagnostics) {
    if (d.code == "segment.empty-frames" && d.message.find("0-2") != std::string::npos) {
      reported = true;
    }
  }
  EXPECT_TRUE(reported);
}

TEST(ClassicalSegmenterTest, AVideoWithoutAnySubjectIsAnErrorThatSaysWhatToTry) {
  const auto clip = testing::MakeSyntheticClip(160, 90, 4, 4);
  auto result = SegmentClassical(clip.video, ClassicalParams{}, "");
  ASSERT_FALSE(result);
  EXPECT_EQ(result.error().code, ErrorCode::kInfeasible);
  EXPECT_NE(result.error().message.find("no subject found in any of the 4 frames"),
            std::string::npos);
  EXPECT_NE(result.error().message.find("isnet"), std::string::npos);
}

TEST(ClassicalSegmenterTest, TheSameVideoGivesIdenticalMasks) {
  const auto clip = testing::MakeSyntheticClip(160, 90, 5, 0);
  auto a = SegmentClassical(clip.video, ClassicalParams{}, "a red ball");
  auto b = SegmentClassical(clip.video, ClassicalParams{}, "a red ball");
  ASSERT_TRUE(a && b);
  for (int t = 0; t < clip.video.FrameCount(); ++t) {
    EXPECT_EQ(cv::countNonZero(a->masks.Frame(t) != b->masks.Frame(t)), 0) << "frame " << t;
  }
}

TEST(ClassicalSegmenterTest, AnEmptyVideoIsAnInvalidArgument) {
  auto result = SegmentClassical(Video(64, 64, 16.0), ClassicalParams{}, "");
  ASSERT_FALSE(result);
  EXPECT_EQ(result.error().code, ErrorCode::kInvalidArgument);
}

TEST(ClassicalSegmenterTest, AFlowDistrustErrorNotAboveTheTrustErrorIsRejectedByName) {
  const auto clip = testing::MakeSyntheticClip(160, 90, 2, 0);
  ClassicalParams params;
  params.flow_trust_error = 30.0;
  params.flow_distrust_error = 20.0;
  auto result = SegmentClassical(clip.video, params, "");
  ASSERT_FALSE(result);
  EXPECT_EQ(result.error().code, ErrorCode::kInvalidParams);
  EXPECT_NE(result.error().message.find("segment.flow_distrust_error"), std::string::npos);
  EXPECT_NE(result.error().message.find("segment.flow_trust_error"), std::string::npos);
}

TEST(ClassicalSegmenterTest, APassOrderOutsideTheClipIsRejectedByName) {
  const auto clip = testing::MakeSyntheticClip(160, 90, 2, 0);
  ClassicalParams params;
  params.start_fraction = 1.5;
  auto result = SegmentClassical(clip.video, params, "");
  ASSERT_FALSE(result);
  EXPECT_NE(result.error().message.find("segment.start_fraction"), std::string::npos);
  params = ClassicalParams{};
  params.restart_frames = -1;
  result = SegmentClassical(clip.video, params, "");
  ASSERT_FALSE(result);
  EXPECT_NE(result.error().message.find("segment.restart_frames"), std::string::npos);
  params = ClassicalParams{};
  params.moving_restart_fraction = -0.1;
  result = SegmentClassical(clip.video, params, "");
  ASSERT_FALSE(result);
  EXPECT_NE(result.error().message.find("segment.moving_restart_fraction"), std::string::npos);
}

TEST(ClassicalSegmenterTest, EveryPassOrderSegmentsEveryFrame) {
  // From the first frame, from mid-clip, from the last; with and without restarted frames (more
  // than the clip has, too): every frame gets its mask, the absent subject's frames none.
  const auto clip = testing::MakeSyntheticClip(320, 180, 10, kAbsentFrames);
  for (const double start : {0.0, 0.5, 1.0}) {
    for (const int restart : {0, 4, 50}) {
      ClassicalParams params;
      params.start_fraction = start;
      params.restart_frames = restart;
      auto result = SegmentClassical(clip.video, params, "");
      ASSERT_TRUE(result) << result.error().message;
      ASSERT_EQ(result->masks.FrameCount(), clip.video.FrameCount());
      for (int t = 0; t < kAbsentFrames; ++t) {
        EXPECT_EQ(result->masks.Area(t), 0) << "start " << start << " restart " << restart;
      }
      for (int t = kAbsentFrames; t < clip.video.FrameCount(); ++t) {
        EXPECT_GT(MaskIou(result->masks.Frame(t), clip.truth.Frame(t)), kWorstIouBound)
            << "frame " << t << " start " << start << " restart " << restart;
      }
    }
  }
}

TEST(PromptColorsTest, ColourWordsOfTheSegmentationPromptBecomeSubjectColours) {
  EXPECT_FALSE(PromptColors("a white horse").empty());
  EXPECT_FALSE(PromptColors("A dark-blue whale").empty());
  EXPECT_TRUE(PromptColors("a horse").empty());
  EXPECT_GT(PromptColors("a red and white bird").size(), PromptColors("a red bird").size());
}

}  // namespace
}  // namespace swan::segment
