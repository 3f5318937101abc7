#include "core/track/tracker.h"

#include <gtest/gtest.h>
#include <tbb/global_control.h>

#include <algorithm>
#include <cmath>
#include <cstdio>

#include "core/track/metrics.h"
#include "tests/core/track/synthetic_clip.h"

namespace swan::track {
namespace {

using testing::BlobClip;
using testing::BlobClipSpec;
using testing::MakeBlobClip;

TrackParams SmallParams(int points) {
  TrackParams p;
  p.max_points = points;
  p.seed = 3;
  return p;
}

// Median over segments of the per-frame error against the blob's true rigid motion.
double MedianMotionErrorPx(const TrackSet& tracks, const Eigen::Vector2f& velocity) {
  std::vector<double> errors;
  for (const TrackSegment& seg : tracks.segments) {
    for (int k = 1; k < seg.Length(); ++k) {
      const Eigen::Vector2f expected = seg.positions_px[0] + static_cast<float>(k) * velocity;
      errors.push_back((seg.positions_px[static_cast<std::size_t>(k)] - expected).norm());
    }
  }
  if (errors.empty()) return 0.0;
  std::nth_element(errors.begin(), errors.begin() + static_cast<std::ptrdiff_t>(errors.size() / 2),
                   errors.end());
  return errors[errors.size() / 2];
}

TEST(TrackerTest, AMovingTexturedBlobIsCoveredAndFollowed) {
  constexpr double kMinCoverageMean = 0.95;
  constexpr double kMinCoverage = 0.85;
  constexpr double kMinActiveRatio = 0.9;
  constexpr double kMaxMedianErrorPx = 1.0;
  constexpr double kMaxUniformityCv = 0.3;
  const BlobClipSpec spec;
  const BlobClip clip = MakeBlobClip(spec);
  auto result = TrackPoints(clip.video, clip.masks, SmallParams(60));
  ASSERT_TRUE(result) << result.error().message;
  ASSERT_TRUE(result->tracks.Validate());
  MetricsOptions options;
  options.d_cov_px = result->stats.d_cov_px;
  options.max_points = 60;
  auto m = ComputeTrackMetrics(result->tracks, clip.masks, options);
  ASSERT_TRUE(m) << m.error().message;
  EXPECT_GE(m->coverage_mean, kMinCoverageMean);
  EXPECT_GE(m->coverage_min, kMinCoverage);
  EXPECT_GE(m->active_ratio_min, kMinActiveRatio);
  EXPECT_LE(m->uniformity_cv, kMaxUniformityCv);
  EXPECT_LE(MedianMotionErrorPx(result->tracks, spec.velocity), kMaxMedianErrorPx);
  for (int f = 0; f < spec.frames; ++f) EXPECT_LE(result->tracks.ActiveCount(f), 60);
  // Colours come from the blob's texture, not the grey background.
  int grey = 0;
  for (const TrackSegment& seg : result->tracks.segments) {
    for (const auto& c : seg.colours_rgb) grey += (c[0] == 128 && c[1] == 128 && c[2] == 128);
  }
  EXPECT_LT(grey, 3);
}

TEST(TrackerTest, TheTrackingSpringReachesTheFlowTarget) {
  // Only the spring: the force field must land on psi_T's prediction (the authors' single unit
  // RK4 step lags by 45 %).
  constexpr double kMaxLag = 0.02;
  const BlobClip clip = MakeBlobClip(BlobClipSpec{});
  TrackParams p = SmallParams(40);
  p.repel_weight = 0.0;
  p.boundary_weight = 0.0;
  auto result = TrackPoints(clip.video, clip.masks, p);
  ASSERT_TRUE(result) << result.error().message;
  EXPECT_LT(std::abs(result->stats.tracking_lag), kMaxLag);
}

TEST(TrackerTest, OutliersGoWhenTheMaskShrinks) {
  // The blob shrinks quickly; points left outside the mask by more than d_outlier are culled, so
  // every recorded point stays within d_outlier (plus one frame of shrinkage) of the mask.
  BlobClipSpec spec;
  spec.velocity = {0.0F, 0.0F};
  spec.growth_per_frame = 0.93F;
  const BlobClip clip = MakeBlobClip(spec);
  TrackParams p = SmallParams(60);
  p.boundary_weight = 0.0;  // no force keeps the points in: only culling does
  auto result = TrackPoints(clip.video, clip.masks, p);
  ASSERT_TRUE(result) << result.error().message;
  EXPECT_GT(result->stats.culled_outlier + result->stats.culled_crowd, 0);
  for (const TrackSegment& seg : result->tracks.segments) {
    for (int k = 0; k < seg.Length(); ++k) {
      const SignedDistanceField f = ComputeSignedDistance(clip.masks.Frame(seg.start_frame + k));
      EXPECT_GE(SampleBilinear(f.sdf, seg.positions_px[static_cast<std::size_t>(k)]),
                -p.outlier_margin_px - 0.5);
    }
  }
}

TEST(TrackerTest, AGrowingMaskGetsNewPointsUpToTheTarget) {
  BlobClipSpec spec;
  spec.velocity = {0.0F, 0.0F};
  spec.start_centre = {80.0F, 60.0F};
  spec.radii = {20.0F, 14.0F};
  spec.growth_per_frame = 1.06F;
  const BlobClip clip = MakeBlobClip(spec);
  auto result = TrackPoints(clip.video, clip.masks, SmallParams(80));
  ASSERT_TRUE(result) << result.error().message;
  EXPECT_GT(result->stats.inserted, 20);
  const int last = spec.frames - 1;
  // Eq. 8 stops early once every mask pixel is within d_cov of a point, so the count may stay
  // somewhat below K(t) while the subject is covered.
  constexpr double kMinActiveRatio = 0.75;
  constexpr double kMinCoverage = 0.9;
  EXPECT_GE(result->tracks.ActiveCount(last),
            static_cast<int>(kMinActiveRatio *
                             result->stats.target_count[static_cast<std::size_t>(last)]));
  MetricsOptions options;
  options.d_cov_px = result->stats.d_cov_px;
  auto m = ComputeTrackMetrics(result->tracks, clip.masks, options);
  ASSERT_TRUE(m);
  EXPECT_GE(m->coverage_min, kMinCoverage);
}

TEST(TrackerTest, TheSameSeedGivesIdenticalOutputWithOneAndTwoThreads) {
  const BlobClip clip = MakeBlobClip(BlobClipSpec{});
  const auto run = [&](int threads) {
    tbb::global_control limit(tbb::global_control::max_allowed_parallelism,
                              static_cast<std::size_t>(threads));
    return TrackPoints(clip.video, clip.masks, SmallParams(60));
  };
  auto one = run(1);
  auto two = run(2);
  ASSERT_TRUE(one && two);
  ASSERT_EQ(one->tracks.segments.size(), two->tracks.segments.size());
  for (std::size_t i = 0; i < one->tracks.segments.size(); ++i) {
    const TrackSegment& a = one->tracks.segments[i];
    const TrackSegment& b = two->tracks.segments[i];
    ASSERT_EQ(a.start_frame, b.start_frame);
    ASSERT_EQ(a.slot, b.slot);
    ASSERT_EQ(a.positions_px, b.positions_px) << "segment " << i;
    ASSERT_EQ(a.colours_rgb, b.colours_rgb);
  }
}

TEST(TrackerTest, EveryFlowEstimatorFollowsTheBlob) {
  // The sparse estimators' windows straddle the static background at the blob's edge.
  constexpr double kMaxMedianErrorPx = 2.0;
  BlobClipSpec spec;
  spec.frames = 8;
  const BlobClip clip = MakeBlobClip(spec);
  for (FlowMethod method : {FlowMethod::kPyrLk, FlowMethod::kRlof}) {
    TrackParams p = SmallParams(40);
    p.flow.method = method;
    auto result = TrackPoints(clip.video, clip.masks, p);
    ASSERT_TRUE(result) << result.error().message;
    EXPECT_LE(MedianMotionErrorPx(result->tracks, spec.velocity), kMaxMedianErrorPx)
        << "method " << static_cast<int>(method);
  }
}

TEST(PersistentTrackerTest, PointsAreNeverTerminatedOrInserted) {
  const BlobClipSpec spec;
  const BlobClip clip = MakeBlobClip(spec);
  auto result = TrackPersistent(clip.video, clip.masks, SmallParams(50));
  ASSERT_TRUE(result) << result.error().message;
  ASSERT_FALSE(result->tracks.segments.empty());
  for (const TrackSegment& seg : result->tracks.segments) {
    EXPECT_EQ(seg.start_frame, 0);
    EXPECT_EQ(seg.Length(), spec.frames);
  }
  EXPECT_LE(MedianMotionErrorPx(result->tracks, spec.velocity), 1.0);
}

TEST(TrackerTest, MismatchedOrEmptyMasksAreRejectedWithAMessage) {
  const BlobClip clip = MakeBlobClip(BlobClipSpec{});
  MaskSequence empty(clip.video.Width(), clip.video.Height());
  for (int f = 0; f < clip.video.FrameCount(); ++f) {
    (void)empty.AppendMask(cv::Mat::zeros(clip.video.Height(), clip.video.Width(), CV_8UC1));
  }
  auto r = TrackPoints(clip.video, empty, SmallParams(10));
  ASSERT_FALSE(r);
  EXPECT_EQ(r.error().code, ErrorCode::kInvalidArgument);
  EXPECT_NE(r.error().message.find("empty"), std::string::npos);
  MaskSequence short_masks(clip.video.Width(), clip.video.Height());
  (void)short_masks.AppendMask(clip.masks.Frame(0));
  EXPECT_FALSE(TrackPoints(clip.video, short_masks, SmallParams(10)));
  EXPECT_FALSE(TrackPoints(clip.video, clip.masks, SmallParams(0)));
}

TEST(TrackParamsTest, TunedFieldsTakeTheNearestDroneCountsValuesAndExplicitValuesWin) {
  TrackParams p;
  const TrackParams at2000 = ResolveTunedParams(p, 1800);
  EXPECT_DOUBLE_EQ(at2000.repel_weight, 0.40348);
  EXPECT_DOUBLE_EQ(at2000.boundary_margin_px, 3.372);
  const TrackParams at500 = ResolveTunedParams(p, 600);
  EXPECT_DOUBLE_EQ(at500.coverage_factor, 1.17136);
  p.repel_weight = 0.1;  // the hard default the authors' code could not choose explicitly
  EXPECT_DOUBLE_EQ(ResolveTunedParams(p, 500).repel_weight, 0.1);
  // Every field goes through the parameter table and back.
  auto json = TrackParamTable().ToJson(p);
  auto back = TrackParamTable().FromJson(json);
  ASSERT_TRUE(back) << back.error().message;
  EXPECT_DOUBLE_EQ(back->repel_weight, 0.1);
  json["repel_weight"] = -0.5;
  EXPECT_FALSE(TrackParamTable().FromJson(json));
}

}  // namespace
}  // namespace swan::track

namespace swan::track {
namespace {

TEST(PersistentTrackerTest, ASubjectThatEntersLateIsSampledOnItsFirstFrame) {
  const testing::BlobClip clip = testing::MakeBlobClip(testing::BlobClipSpec{});
  constexpr int kEmptyFrames = 3;
  MaskSequence late(clip.video.Width(), clip.video.Height());
  for (int f = 0; f < clip.video.FrameCount(); ++f) {
    (void)late.AppendMask(f < kEmptyFrames
                              ? cv::Mat::zeros(clip.video.Height(), clip.video.Width(), CV_8UC1)
                              : clip.masks.Frame(f));
  }
  TrackParams p;
  p.max_points = 30;
  auto result = TrackPersistent(clip.video, late, p);
  ASSERT_TRUE(result) << result.error().message;
  ASSERT_FALSE(result->tracks.segments.empty());
  for (const TrackSegment& seg : result->tracks.segments) EXPECT_EQ(seg.start_frame, kEmptyFrames);
  // The adaptive tracker starts empty and inserts points once the subject is there.
  auto adaptive = TrackPoints(clip.video, late, p);
  ASSERT_TRUE(adaptive) << adaptive.error().message;
  EXPECT_EQ(adaptive->tracks.ActiveCount(0), 0);
  EXPECT_GT(adaptive->tracks.ActiveCount(kEmptyFrames + 1), p.max_points / 2);
}

}  // namespace
}  // namespace swan::track

namespace swan::track {
namespace {

// psi_T that knows the blob's true motion: every point moves by the clip's velocity and is never
// occluded. It isolates what the force field, culling and insertion do to the tracks.
class ExactBlobFlow final : public FlowEstimator {
 public:
  explicit ExactBlobFlow(const Eigen::Vector2f& velocity) : velocity_(velocity) {}
  Expected<std::vector<FlowPoint>> Advance(int /*frame*/, const Points& points) override {
    std::vector<FlowPoint> out(points.size());
    for (std::size_t i = 0; i < points.size(); ++i) out[i].position = points[i] + velocity_;
    return out;
  }

 private:
  Eigen::Vector2f velocity_;
};

// The largest error of any point against the blob's motion from its segment's start, over the
// points whose segment lasts at least `min_frames`.
double MaxMotionErrorPx(const TrackSet& tracks, const Eigen::Vector2f& velocity) {
  double worst = 0.0;
  for (const TrackSegment& seg : tracks.segments) {
    for (int k = 1; k < seg.Length(); ++k) {
      const Eigen::Vector2f expected = seg.positions_px[0] + static_cast<float>(k) * velocity;
      worst = std::max(worst,
                       static_cast<double>((seg.positions_px[static_cast<std::size_t>(k)] -
                                            expected).norm()));
    }
  }
  return worst;
}

TEST(TrackerTest, WithoutOtherForcesPointsLandExactlyOnTheFlowTarget) {
  // The eq. 5 integration starts at psi_T's target, so the spring leaves no residual lag; started
  // at the previous position it left exp(-w_track * force_time) = 0.8 % of every step behind,
  // which accumulates along the path (1.5 px median over 1 s on the whale-breach clip at
  // 1280x720 with ground-truth flow).
  constexpr double kMaxErrorPx = 1e-3;
  const BlobClipSpec spec;
  const BlobClip clip = MakeBlobClip(spec);
  TrackParams p = SmallParams(40);
  p.repel_weight = 0.0;
  p.boundary_weight = 0.0;
  ExactBlobFlow flow(spec.velocity);
  auto result = TrackPoints(clip.video, clip.masks, p, flow);
  ASSERT_TRUE(result) << result.error().message;
  EXPECT_LT(MaxMotionErrorPx(result->tracks, spec.velocity), kMaxErrorPx);
  p.force_from_target = false;
  ExactBlobFlow again(spec.velocity);
  auto lagging = TrackPoints(clip.video, clip.masks, p, again);
  ASSERT_TRUE(lagging) << lagging.error().message;
  EXPECT_GT(MaxMotionErrorPx(lagging->tracks, spec.velocity), 10 * kMaxErrorPx);
}

}  // namespace
}  // namespace swan::track

namespace swan::track {
namespace {

TEST(TrackerTest, PointsOnAnEmergingSubjectStayOnTheSurface) {
  // The mask grows over a still texture, as the breaching whale rises out of the water. With the
  // exact flow every point should stay put; the repulsion at r_repel = 1.5 l_rho (the authors'
  // value) pushes the whole set outwards into the newly visible area, r_repel = 0.75 l_rho only
  // separates points closer than the normal spacing.
  BlobClipSpec spec;
  spec.velocity = {0.0F, 0.0F};
  spec.start_centre = {80.0F, 60.0F};
  spec.radii = {24.0F, 17.0F};
  spec.growth_per_frame = 1.04F;
  const BlobClip clip = MakeBlobClip(spec);
  const auto median_error = [&](double repel_radius_factor) {
    TrackParams p = SmallParams(80);
    p.repel_radius_factor = repel_radius_factor;
    ExactBlobFlow flow(spec.velocity);
    auto result = TrackPoints(clip.video, clip.masks, p, flow);
    EXPECT_TRUE(result) << result.error().message;
    return result ? MedianMotionErrorPx(result->tracks, spec.velocity) : 1e9;
  };
  const double ours = median_error(TrackParams{}.repel_radius_factor);
  const double authors = median_error(kTuned);
  std::printf("median error: r_repel 0.75 l_rho %.3f px, 1.5 l_rho %.3f px\n", ours, authors);
  EXPECT_LT(ours, 0.25);
  EXPECT_LT(ours, 0.5 * authors);
}

}  // namespace
}  // namespace swan::track
