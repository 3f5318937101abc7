#include "core/plan/quintic.h"

#include <gtest/gtest.h>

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

}  // namespace
}  // namespace swan::plan
