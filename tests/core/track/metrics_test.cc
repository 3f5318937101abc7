#include "core/track/metrics.h"

#include <gtest/gtest.h>

#include <opencv2/imgproc.hpp>

#include "core/studio/studio_ground_truth.h"

namespace swan::track {
namespace {

constexpr int kW = 64;
constexpr int kH = 48;

MaskSequence FullMasks(int frames) {
  MaskSequence masks(kW, kH);
  for (int f = 0; f < frames; ++f)
    (void)masks.AppendMask(cv::Mat(kH, kW, CV_8UC1, cv::Scalar(255)));
  return masks;
}

TrackSegment Segment(int start, std::vector<Eigen::Vector2f> positions) {
  TrackSegment s;
  s.start_frame = start;
  s.colours_rgb.resize(positions.size());
  s.positions_px = std::move(positions);
  return s;
}

TrackSet Tracks(int frames) {
  TrackSet t;
  t.width = kW;
  t.height = kH;
  t.fps = 4.0;
  t.frame_count = frames;
  return t;
}

TEST(TrackMetricsTest, CoverageCountsMaskPixelsWithinTheCoverageRadius) {
  TrackSet tracks = Tracks(2);
  tracks.segments.push_back(Segment(0, {{32.5F, 24.5F}, {32.5F, 24.5F}}));
  MetricsOptions options;
  options.d_cov_px = 5.0;
  options.max_points = 1;
  auto m = ComputeTrackMetrics(tracks, FullMasks(2), options);
  ASSERT_TRUE(m);
  // About pi * 5^2 of the 64 x 48 pixels.
  EXPECT_NEAR(m->coverage_mean, M_PI * 25.0 / (kW * kH), 0.005);
  EXPECT_DOUBLE_EQ(m->active_ratio_mean, 1.0);
  EXPECT_DOUBLE_EQ(m->churn_per_point_s, 0.0);
}

TEST(TrackMetricsTest, ChurnCountsTerminationsPerActivePointPerSecond) {
  TrackSet tracks = Tracks(4);                                  // 1 s at 4 fps
  tracks.segments.push_back(Segment(0, {{10, 10}, {10, 10}}));  // ends early
  tracks.segments.push_back(Segment(2, {{10, 10}, {10, 10}}));  // to the end
  tracks.segments.push_back(Segment(0, {{40, 10}, {40, 10}, {40, 10}, {40, 10}}));
  MetricsOptions options;
  auto m = ComputeTrackMetrics(tracks, FullMasks(4), options);
  ASSERT_TRUE(m);
  EXPECT_DOUBLE_EQ(m->mean_active, 2.0);
  EXPECT_DOUBLE_EQ(m->churn_per_point_s, 1.0 / (2.0 * 1.0));
}

// Surface maps of a plane (part 1, left half) and a second part (right half) translating right by
// `shift` px per frame, with u, v proportional to the material position.
std::vector<cv::Mat> MovingSurface(int frames, int shift) {
  std::vector<cv::Mat> maps;
  for (int f = 0; f < frames; ++f) {
    cv::Mat m(kH, kW, CV_16UC3, cv::Scalar(0, 0, 0));
    for (int r = 0; r < kH; ++r) {
      for (int c = 0; c < kW; ++c) {
        const int material = c - f * shift;
        if (material < 0) continue;
        studio::SurfaceSample s;
        s.part = c < kW / 2 ? 1 : 2;
        s.u = static_cast<float>(material) / 200.0F;
        s.v = static_cast<float>(r) / 200.0F;
        m.at<cv::Vec3w>(r, c) = studio::EncodeSurfacePixel(s);
      }
    }
    maps.push_back(m);
  }
  return maps;
}

TEST(TrackMetricsTest, DriftIsTheDistanceToWhereTheStartingSurfacePointIsNow) {
  constexpr double kTolerancePx = 0.75;
  const int frames = 8;  // fps 4: windows of 4 frames
  TrackSet tracks = Tracks(frames);
  std::vector<Eigen::Vector2f> follows;
  std::vector<Eigen::Vector2f> stays;
  for (int f = 0; f < frames; ++f) {
    follows.emplace_back(5.5F + static_cast<float>(f), 20.5F);
    stays.emplace_back(5.5F, 30.5F);
  }
  tracks.segments.push_back(Segment(0, follows));
  tracks.segments.push_back(Segment(0, stays));
  MetricsOptions options;
  options.max_uv_distance = 0.02;
  auto m = ComputeTrackMetrics(tracks, FullMasks(frames), options);
  ASSERT_TRUE(m);
  ASSERT_TRUE(AddGroundTruthMetrics(tracks, MovingSurface(frames, 1), options, *m));
  ASSERT_TRUE(m->drift_median_px);
  // The follower drifts 0 px, the static point 4 px per 1 s window.
  EXPECT_NEAR(*m->drift_mean_px, 2.0, kTolerancePx);
  EXPECT_NEAR(*m->drift_p90_px, 4.0, kTolerancePx);
  EXPECT_GT(m->drift_samples, 0);
  EXPECT_DOUBLE_EQ(*m->part_jump_rate, 0.0);
}

TEST(TrackMetricsTest, APointThatCrossesOntoAnotherPartCountsAsAJump) {
  const int frames = 8;
  TrackSet tracks = Tracks(frames);
  std::vector<Eigen::Vector2f> crosser;
  std::vector<Eigen::Vector2f> stays;
  for (int f = 0; f < frames; ++f) {
    crosser.emplace_back(26.5F + 2.0F * static_cast<float>(f), 20.5F);  // part 1 -> part 2
    stays.emplace_back(10.5F + static_cast<float>(f), 30.5F);
  }
  tracks.segments.push_back(Segment(0, crosser));
  tracks.segments.push_back(Segment(0, stays));
  MetricsOptions options;
  auto m = ComputeTrackMetrics(tracks, FullMasks(frames), options);
  ASSERT_TRUE(m);
  ASSERT_TRUE(AddGroundTruthMetrics(tracks, MovingSurface(frames, 1), options, *m));
  EXPECT_DOUBLE_EQ(*m->part_jump_rate, 0.5);
}

}  // namespace
}  // namespace swan::track
