#include "core/plan/quintic.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <vector>

namespace swan::plan {
namespace {

constexpr double kEndTolerance = 1e-9;

TEST(QuinticTest, HermiteQuinticMatchesPositionVelocityAndAccelerationAtBothEnds) {
  State3 a;
  a.p = {1, 2, 3};
  a.v = {0.5, -0.2, 0.1};
  a.a = {0.1, 0.3, -0.4};
  State3 b;
  b.p = {-2, 0.5, 4};
  b.v = {-0.3, 0.4, 0.0};
  b.a = {0.0, -0.2, 0.6};
  const Quintic q = QuinticHermite(a, b, 2.5);
  EXPECT_LT((q.Evaluate(0.0, 0) - a.p).norm(), kEndTolerance);
  EXPECT_LT((q.Evaluate(0.0, 1) - a.v).norm(), kEndTolerance);
  EXPECT_LT((q.Evaluate(0.0, 2) - a.a).norm(), kEndTolerance);
  EXPECT_LT((q.Evaluate(2.5, 0) - b.p).norm(), kEndTolerance);
  EXPECT_LT((q.Evaluate(2.5, 1) - b.v).norm(), kEndTolerance);
  EXPECT_LT((q.Evaluate(2.5, 2) - b.a).norm(), kEndTolerance);
  const Quintic s = q.Shifted(1.0, 1.5);
  EXPECT_LT((s.Evaluate(0.7, 1) - q.Evaluate(1.7, 1)).norm(), kEndTolerance);
}

TEST(QuinticTest, MinimumDurationMeetsTheLimitsAndIsNearlyTight) {
  State3 a;
  State3 b;
  b.p = {3, 0, 1};
  b.v = {0.4, 0, 0};
  const Limits limits{1.0, 1.0, 2.0};
  const double t = MinimumQuinticDuration(a, b, limits);
  EXPECT_TRUE(WithinLimits(SamplePeaks(QuinticHermite(a, b, t)), limits));
  EXPECT_FALSE(WithinLimits(SamplePeaks(QuinticHermite(a, b, 0.98 * t)), limits));
}

TEST(QuinticTest, RestToRestDurationReachesTheSpeedOrAccelerationLimit) {
  State3 a;
  State3 b;
  b.p = {0, 0, 2};
  const double t = RestToRestDuration(2.0, 1.0, 2.0);
  const Peaks p = SamplePeaks(QuinticHermite(a, b, t), 200);
  EXPECT_LE(p.speed, 1.0 + 1e-3);
  EXPECT_LE(p.accel, 2.0 + 1e-3);
  EXPECT_GT(std::max(p.speed / 1.0, p.accel / 2.0), 0.99);
}

// The largest distance of sampled points of `pieces` from the segment a -> b.
double MaxOffChord(const std::vector<Quintic>& pieces, const Eigen::Vector3d& a,
                   const Eigen::Vector3d& b) {
  double worst = 0.0;
  for (const Quintic& q : pieces) {
    for (int i = 0; i <= 400; ++i) {
      const Eigen::Vector3d p = q.Evaluate(q.duration_s * i / 400.0);
      const double u = std::clamp((p - a).dot(b - a) / (b - a).squaredNorm(), 0.0, 1.0);
      worst = std::max(worst, (p - (a + u * (b - a))).norm());
    }
  }
  return worst;
}

TEST(QuinticTest, ALongTransitionBrakesGlidesAndAcceleratesInsteadOfSwingingFarOffItsChord) {
  // A segment ends 2 m up moving down at 0.3 m/s; the next starts 4 m away 200 s later moving
  // up: the single quintic keeps descending for tens of seconds, metres below the floor.
  State3 a;
  a.p = {0, 0, 2};
  a.v = {0.1, 0, -0.3};
  a.a = {0, 0, 0.05};
  State3 b;
  b.p = {4, 0, 2};
  b.v = {0, 0, 0.3};
  const double duration = 200.0;
  const Limits limits{1.73, 1.73, 2.83};
  const Quintic single = QuinticHermite(a, b, duration);
  double lowest_single = 1e9;
  for (int i = 0; i <= 400; ++i) {
    lowest_single = std::min(lowest_single, single.Evaluate(duration * i / 400.0).z());
  }
  ASSERT_LT(lowest_single, -4.0) << "the case must show the single quintic's swing";

  const std::vector<Quintic> pieces = TransitionQuintics(a, b, duration, limits);
  ASSERT_EQ(pieces.size(), 3u);
  double total = 0.0;
  for (const Quintic& q : pieces) total += q.duration_s;
  EXPECT_NEAR(total, duration, 1e-9);
  // C^2 at the ends and at both joins.
  constexpr double kJoinTolerance = 1e-9;
  for (int k = 0; k <= 2; ++k) {
    const Eigen::Vector3d start = k == 0 ? a.p : (k == 1 ? a.v : a.a);
    const Eigen::Vector3d end = k == 0 ? b.p : (k == 1 ? b.v : b.a);
    EXPECT_LT((pieces.front().Evaluate(0.0, k) - start).norm(), kJoinTolerance) << k;
    EXPECT_LT((pieces.back().Evaluate(pieces.back().duration_s, k) - end).norm(), kJoinTolerance)
        << k;
    for (std::size_t i = 0; i + 1 < pieces.size(); ++i) {
      EXPECT_LT(
          (pieces[i].Evaluate(pieces[i].duration_s, k) - pieces[i + 1].Evaluate(0.0, k)).norm(),
          kJoinTolerance)
          << "join " << i << ", derivative " << k;
    }
  }
  // Within half the limits, and close to the chord: no further off it than the braking
  // distances (0.3 m/s braked at up to 1.4 m/s^2 stops within centimetres; the bound is loose).
  const Limits half{0.5 * limits.speed_mps, 0.5 * limits.vertical_speed_mps,
                    0.5 * limits.accel_mps2};
  for (const Quintic& q : pieces) EXPECT_TRUE(WithinLimits(SamplePeaks(q, 200), half));
  constexpr double kMaxOffChordM = 0.25;
  EXPECT_LT(MaxOffChord(pieces, a.p, b.p), kMaxOffChordM);
  EXPECT_GT(MaxOffChord({single}, a.p, b.p), 20.0 * kMaxOffChordM);
}

TEST(QuinticTest, AShortTransitionStaysTheSingleQuinticOfEquationNine) {
  State3 a;
  a.v = {0.6, 0, 0};
  State3 b;
  b.p = {1.5, 0, 0};
  b.v = {0.6, 0, 0};
  const Limits limits{1.73, 1.73, 2.83};
  const double duration = MinimumQuinticDuration(a, b, limits);
  const std::vector<Quintic> pieces = TransitionQuintics(a, b, duration, limits);
  ASSERT_EQ(pieces.size(), 1u);
  EXPECT_LT((pieces[0].Evaluate(duration) - b.p).norm(), kEndTolerance);
}

}  // namespace
}  // namespace swan::plan
