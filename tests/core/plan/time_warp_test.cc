#include "core/plan/time_warp.h"

#include <gtest/gtest.h>

#include <cmath>
#include <functional>
#include <vector>

namespace swan::plan {
namespace {

// Relative slack on the limits (the tempo planner checks samples; the quintic between knots
// follows them closely).
constexpr double kLimitTolerance = 0.02;
// Jumps of u, du/dt, d2u/dt2 across a knot (round-off of the quintic's power basis).
constexpr double kContinuityTolerance = 1e-6;
constexpr int kSamplesPerFrame = 4;

// Samples of a speed profile given per video frame (metres per frame).
std::vector<MotionSample> SpeedSamples(int frames, const std::function<double(double)>& speed) {
  std::vector<MotionSample> out;
  for (int k = 0; k <= (frames - 1) * kSamplesPerFrame; ++k) {
    MotionSample m;
    m.speed_mpf = speed(static_cast<double>(k) / kSamplesPerFrame);
    out.push_back(m);
  }
  return out;
}

TempoLimits Limits(double kappa) {
  TempoLimits l;
  l.speed_mps = 1.0;
  l.vertical_speed_mps = 1.0;
  l.accel_mps2 = 2.0;
  l.max_rate_fps = 30.0;
  l.max_log_rate_change_per_s = kappa;
  return l;
}

TEST(TimeWarpTest, UniformMotionPlaysAtTheOneRateThatMeetsTheSpeedLimit) {
  constexpr int kFrames = 50;
  const auto samples = SpeedSamples(kFrames, [](double) { return 0.1; });
  auto plan = PlanTempo(samples, kSamplesPerFrame, 0, kFrames - 1, Limits(0.25));
  ASSERT_TRUE(plan) << plan.error().message;
  // 1 m/s over 0.1 m per frame: 10 frames per second, everywhere.
  EXPECT_NEAR(plan->warp.Duration(), (kFrames - 1) / 10.0, 1e-9);
  for (double r : plan->warp.KnotRates()) EXPECT_NEAR(r, 10.0, 1e-9);
  EXPECT_EQ(plan->binding, TempoConstraint::kSpeed);
}

TEST(TimeWarpTest, AStillClipIsNeverPlayedFasterThanItsOwnPace) {
  const auto samples = SpeedSamples(20, [](double) { return 0.0; });
  auto plan = PlanTempo(samples, kSamplesPerFrame, 5, 24, Limits(0.25));
  ASSERT_TRUE(plan) << plan.error().message;
  EXPECT_NEAR(plan->warp.Duration(), 19.0 / 30.0, 1e-9);
  EXPECT_EQ(plan->binding, TempoConstraint::kClipPace);
  EXPECT_EQ(plan->warp.FirstFrame(), 5);
  EXPECT_EQ(plan->warp.LastFrame(), 24);
}

TEST(TimeWarpTest, AccelerationAloneSetsTheRateOfItsSquareRoot) {
  std::vector<MotionSample> samples(static_cast<std::size_t>(10 * kSamplesPerFrame + 1));
  for (auto& s : samples) s.accel_mpf2 = 0.08;
  auto plan = PlanTempo(samples, kSamplesPerFrame, 0, 10, Limits(0.0));
  ASSERT_TRUE(plan) << plan.error().message;
  // r^2 * 0.08 <= 2: r = 5 frames per second.
  EXPECT_NEAR(plan->warp.Duration(), 10.0 / 5.0, 1e-9);
  EXPECT_EQ(plan->binding, TempoConstraint::kAcceleration);
}

class BurstTest : public ::testing::Test {
 protected:
  // Slow motion (0.1 m per frame) with a fast burst (1 m per frame) over frames 60-64.
  static constexpr int kFrames = 200;
  static constexpr double kKappa = 1.0;
  static double Speed(double u) { return (u >= 60.0 && u <= 64.0) ? 1.0 : 0.1; }
  void SetUp() override {
    auto plan =
        PlanTempo(SpeedSamples(kFrames, Speed), kSamplesPerFrame, 0, kFrames - 1, Limits(kKappa));
    ASSERT_TRUE(plan) << plan.error().message;
    plan_ = std::move(*plan);
  }
  TempoPlan plan_;
};

TEST_F(BurstTest, TheSpeedLimitHoldsEverywhere) {
  const TimeWarp& w = plan_.warp;
  for (int k = 0; k <= 20000; ++k) {
    const WarpState s = w.At(w.Duration() * k / 20000.0);
    ASSERT_LE(Speed(s.frame) * s.rate_fps, 1.0 * (1.0 + kLimitTolerance)) << "frame " << s.frame;
  }
}

TEST_F(BurstTest, TheMapIsMonotoneAndC2) {
  const TimeWarp& w = plan_.warp;
  for (int k = 0; k <= 20000; ++k) {
    ASSERT_GT(w.At(w.Duration() * k / 20000.0).rate_fps, 0.0);
  }
  const auto& times = w.KnotTimes();
  for (std::size_t i = 1; i + 1 < times.size(); ++i) {
    const double eps = 1e-9;
    const WarpState a = w.At(times[i] - eps);
    const WarpState b = w.At(times[i] + eps);
    EXPECT_NEAR(a.frame, b.frame, kContinuityTolerance);
    EXPECT_NEAR(a.rate_fps, b.rate_fps, kContinuityTolerance);
    EXPECT_NEAR(a.rate_change_fps2, b.rate_change_fps2,
                1e-4 * (1.0 + std::abs(a.rate_change_fps2)));
    EXPECT_NEAR(w.At(times[i]).frame, static_cast<double>(i), 1e-12);
  }
}

TEST_F(BurstTest, TheTempoChangesNoFasterThanItsBound) {
  const TimeWarp& w = plan_.warp;
  double worst = 0.0;
  for (int k = 0; k <= 20000; ++k) {
    const WarpState s = w.At(w.Duration() * k / 20000.0);
    worst = std::max(worst, std::abs(s.rate_change_fps2) / s.rate_fps);
  }
  EXPECT_LE(worst, kKappa * (1.0 + 0.1));
  EXPECT_GT(worst, 0.5 * kKappa);  // it does slow down and speed up again
}

TEST_F(BurstTest, OnlyTheBurstIsSlowedDown) {
  const TimeWarp& w = plan_.warp;
  // At the burst: 1 frame per second; far from it, the slow motion's own 10.
  EXPECT_NEAR(w.At(w.TimeAtFrame(62.0)).rate_fps, 1.0, 0.02);
  EXPECT_NEAR(w.At(w.TimeAtFrame(5.0)).rate_fps, 10.0, 1e-6);
  EXPECT_NEAR(w.At(w.TimeAtFrame(190.0)).rate_fps, 10.0, 1e-6);
  // A uniform scale would play all 199 frames at 1 frame per second.
  EXPECT_LT(w.Duration(), 0.25 * 199.0);
  EXPECT_EQ(plan_.binding, TempoConstraint::kSpeed);
  EXPECT_NEAR(plan_.slowest_frame, 62.0, 3.0);
}

TEST_F(BurstTest, TimeAtFrameInvertsTheMap) {
  const TimeWarp& w = plan_.warp;
  for (double u : {0.0, 0.25, 10.5, 59.9, 61.3, 64.7, 150.01, 199.0}) {
    EXPECT_NEAR(w.At(w.TimeAtFrame(u)).frame, u, 1e-9) << u;
  }
  const TimeWarp slow = w.Scaled(2.0);
  EXPECT_NEAR(slow.Duration(), 2.0 * w.Duration(), 1e-9);
  EXPECT_NEAR(slow.At(2.0 * w.TimeAtFrame(61.3)).frame, 61.3, 1e-9);
  EXPECT_NEAR(slow.At(2.0 * w.TimeAtFrame(61.3)).rate_fps, 0.5 * w.At(w.TimeAtFrame(61.3)).rate_fps,
              1e-9);
}

TEST(TimeWarpTest, ASlowdownBeyondTheArtistsLimitFailsAndSaysWhere) {
  auto limits = Limits(0.25);
  limits.min_rate_fps = 5.0;  // at most 6 x slower than the 30 fps clip
  const auto samples =
      SpeedSamples(100, [](double u) { return u >= 40.0 && u <= 42.0 ? 1.0 : 0.1; });
  auto plan = PlanTempo(samples, kSamplesPerFrame, 0, 99, limits);
  ASSERT_FALSE(plan);
  EXPECT_EQ(plan.error().code, ErrorCode::kInfeasible);
  EXPECT_NE(plan.error().message.find("plan.max_slowdown"), std::string::npos);
  EXPECT_NE(plan.error().message.find("frame 40"), std::string::npos) << plan.error().message;
}

TEST(TimeWarpTest, KnotsThatDoNotIncreaseAreRejected) {
  EXPECT_FALSE(TimeWarp::FromKnots(0, {0.0, 1.0, 1.0}, {1.0, 1.0, 1.0}, {0.0, 0.0, 0.0}));
  EXPECT_FALSE(TimeWarp::FromKnots(0, {0.0, 1.0}, {1.0, -1.0}, {0.0, 0.0}));
  // A rate change far too large for the spacing makes the quintic turn back.
  EXPECT_FALSE(TimeWarp::FromKnots(0, {0.0, 1.0}, {1.0, 1.0}, {-200.0, 200.0}));
  EXPECT_TRUE(TimeWarp::FromKnots(0, {0.0, 1.0}, {1.0, 1.0}, {0.0, 0.0}));
}

}  // namespace
}  // namespace swan::plan
