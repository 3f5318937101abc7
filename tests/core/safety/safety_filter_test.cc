#include "core/safety/safety_filter.h"

#include <gtest/gtest.h>
#include <tbb/global_control.h>

#include <algorithm>
#include <cmath>
#include <limits>

#include "core/safety/synthetic_plans.h"

namespace swan::safety {
namespace {

// Dense sampling of the exported splines (80 Hz, 10x the MPC rate) for the tests' own checks.
constexpr double kSampleRateHz = 80.0;
// The exported spline may exceed the MPC's (margin-reduced) limits slightly between waypoints.
constexpr double kLimitSlack = 1.0;

struct Sampled {
  double min_envelope_distance = std::numeric_limits<double>::infinity();
  double max_speed_mps = 0.0;
  double max_accel_mps2 = 0.0;
};

Sampled Sample(const Show& show, const VehiclePreset& preset) {
  Sampled s;
  const Eigen::Vector3d inv_e = preset.Envelope().cwiseInverse();
  const int samples = static_cast<int>(show.duration_s * kSampleRateHz);
  std::vector<Eigen::Vector3d> at(show.drones.size());
  for (int i = 0; i <= samples; ++i) {
    const double t = i / kSampleRateHz;
    for (std::size_t d = 0; d < show.drones.size(); ++d) {
      at[d] = show.drones[d].path.Evaluate(t);
      s.max_speed_mps = std::max(s.max_speed_mps, show.drones[d].path.Evaluate(t, 1).norm());
      s.max_accel_mps2 = std::max(s.max_accel_mps2, show.drones[d].path.Evaluate(t, 2).norm());
    }
    for (std::size_t a = 0; a < at.size(); ++a) {
      for (std::size_t b = a + 1; b < at.size(); ++b) {
        s.min_envelope_distance =
            std::min(s.min_envelope_distance, (at[a] - at[b]).cwiseProduct(inv_e).norm());
      }
    }
  }
  return s;
}

bool HasDiagnostic(const Diagnostics& diagnostics, const std::string& code) {
  return std::any_of(diagnostics.begin(), diagnostics.end(),
                     [&](const Diagnostic& d) { return d.code == code; });
}

ShowPlan HeadOnSwap() {
  const Eigen::Vector3d a(-2.0, 0.0, 3.0);
  const Eigen::Vector3d b(2.0, 0.0, 3.0);
  std::vector<PiecewisePolynomial> paths = {SmoothMove(a, b, 1.0, 6.0, 10.0),
                                            SmoothMove(b, a, 1.0, 6.0, 10.0)};
  return PlanFromPaths(std::move(paths), 10.0, "crazyflie-sim");
}

TEST(SafetyFilterTest, TwoDronesSwappingHeadOnEndSeparatedAtTheirTargets) {
  const ShowPlan plan = HeadOnSwap();
  auto result = FilterShow(plan, SafetyParams{});
  ASSERT_TRUE(result) << result.error().message;
  const VehiclePreset preset = *FindVehiclePreset("crazyflie-sim");
  const Sampled s = Sample(result->safe.show, preset);
  EXPECT_GE(s.min_envelope_distance, 1.0);
  EXPECT_EQ(result->stats.waypoint_violations, 0);
  const double end = result->safe.show.duration_s;
  for (int d = 0; d < 2; ++d) {
    const Eigen::Vector3d target = plan.show.drones[static_cast<std::size_t>(d)].path.Evaluate(end);
    EXPECT_LT(
        (result->safe.show.drones[static_cast<std::size_t>(d)].path.Evaluate(end) - target).norm(),
        SafetyParams{}.tracking_tolerance_m)
        << "drone " << d;
  }
}

// The swap forces both drones off their straight line; the stats name where the largest
// deviation from the reference was, and the exported show is that far off there.
TEST(SafetyFilterTest, TheLargestDeviationIsReportedWithItsDroneAndWaypointTime) {
  constexpr double kSplineToWaypointM = 1e-3;
  const ShowPlan plan = HeadOnSwap();
  auto result = FilterShow(plan, SafetyParams{});
  ASSERT_TRUE(result) << result.error().message;
  const SafetyStats& stats = result->stats;
  const VehiclePreset preset = *FindVehiclePreset("crazyflie-sim");
  // Passing each other they must step aside by at least half the xy envelope between them.
  EXPECT_GT(stats.max_deviation_m, 0.5 * preset.Envelope().x());
  EXPECT_LT(stats.max_deviation_m, kOffTrackM);
  EXPECT_EQ(stats.off_track_drone_steps, 0);
  ASSERT_TRUE(stats.max_deviation_drone == 0 || stats.max_deviation_drone == 1);
  EXPECT_GT(stats.max_deviation_time_s, 1.0);  // the move runs from 1 s to 6 s
  EXPECT_LT(stats.max_deviation_time_s, 7.0);
  const auto d = static_cast<std::size_t>(stats.max_deviation_drone);
  const double t = stats.max_deviation_time_s;
  const double there =
      (result->safe.show.drones[d].path.Evaluate(t) - plan.show.drones[d].path.Evaluate(t)).norm();
  EXPECT_NEAR(there, stats.max_deviation_m, kSplineToWaypointM);
}

// The case that AxSwarm's ellipsoid constraint cannot do under Jacobi updates (avoidance =
// "ellipsoid": 1,103 of 4,800 drone-steps failed, 0.34 on the 80 Hz samples): all 50 reach the
// centre together. With separating planes every pair stays clear by construction and the turned
// planes make them circle past each other to their targets.
TEST(SafetyFilterTest, FiftyDronesCrossingThroughOnePointStayClearAndWithinLimits) {
  const ShowPlan plan = CrossingPlan(50, 3.0, 8.0);
  auto result = FilterShow(plan, SafetyParams{});
  ASSERT_TRUE(result) << result.error().message;
  const VehiclePreset preset = *FindVehiclePreset("crazyflie-sim");
  const Sampled s = Sample(result->safe.show, preset);
  EXPECT_GE(s.min_envelope_distance, 1.0);
  EXPECT_LE(s.max_speed_mps, preset.max_speed_mps * kLimitSlack);
  EXPECT_LE(s.max_accel_mps2, preset.max_accel_mps2 * kLimitSlack);
  EXPECT_EQ(result->stats.waypoint_violations, 0);
  // Measured: 1 failed drone-step of 4,800 (it kept its previous plan).
  EXPECT_LE(result->stats.failures, 10);
  // Everybody gets through: at the end each drone is at its target.
  const double end = result->safe.show.duration_s;
  for (std::size_t d = 0; d < plan.show.drones.size(); ++d) {
    const Eigen::Vector3d target = plan.show.drones[d].path.Evaluate(end);
    EXPECT_LT((result->safe.show.drones[d].path.Evaluate(end) - target).norm(),
              SafetyParams{}.tracking_tolerance_m)
        << "drone " << d;
  }
}

TEST(SafetyFilterTest, TheExportedSplinesOfTheSwapStayWithinTheSpeedAndAccelerationLimits) {
  auto result = FilterShow(HeadOnSwap(), SafetyParams{});
  ASSERT_TRUE(result) << result.error().message;
  const VehiclePreset preset = *FindVehiclePreset("crazyflie-sim");
  const Sampled s = Sample(result->safe.show, preset);
  EXPECT_LE(s.max_speed_mps, preset.max_speed_mps * kLimitSlack);
  EXPECT_LE(s.max_accel_mps2, preset.max_accel_mps2 * kLimitSlack);
}

TEST(SafetyFilterTest, AHoveringDroneIsSolvedByTheEarlyExitAndTracksExactly) {
  std::vector<PiecewisePolynomial> paths = {
      PiecewisePolynomial::Constant(Eigen::Vector3d(10.0, 5.0, 3.0), 0.0, 4.0, 5)};
  auto result = FilterShow(PlanFromPaths(std::move(paths), 4.0, "crazyflie-sim"), SafetyParams{});
  ASSERT_TRUE(result) << result.error().message;
  EXPECT_EQ(result->stats.early_exits, result->stats.drone_steps);
  EXPECT_LT(result->stats.max_deviation_m, 1e-6);
}

TEST(SafetyFilterTest, OutputIsBitIdenticalWithOneAndTwoThreads) {
  const ShowPlan plan = CrossingPlan(6, 1.5, 5.0);
  std::string one;
  std::string two;
  {
    tbb::global_control limit(tbb::global_control::max_allowed_parallelism, 1);
    auto result = FilterShow(plan, SafetyParams{});
    ASSERT_TRUE(result);
    one = TrajectoriesHash(result->safe.show);
  }
  {
    tbb::global_control limit(tbb::global_control::max_allowed_parallelism, 2);
    auto result = FilterShow(plan, SafetyParams{});
    ASSERT_TRUE(result);
    two = TrajectoriesHash(result->safe.show);
  }
  EXPECT_EQ(one, two);
}

TEST(SafetyFilterTest, TwoDronesForcedOntoOneWaypointGiveAnErrorDiagnosticNotASilentViolation) {
  // Both start on the same point and are told to stay there: no filter can separate them at
  // t = 0, so the result must say so.
  const Eigen::Vector3d p(0.0, 0.0, 3.0);
  std::vector<PiecewisePolynomial> paths = {PiecewisePolynomial::Constant(p, 0.0, 3.0, 5),
                                            PiecewisePolynomial::Constant(p, 0.0, 3.0, 5)};
  auto result = FilterShow(PlanFromPaths(std::move(paths), 3.0, "crazyflie-sim"), SafetyParams{});
  ASSERT_TRUE(result) << result.error().message;
  EXPECT_GT(result->stats.waypoint_violations, 0);
  EXPECT_LT(result->stats.min_waypoint_envelope_distance, 1.0);
  EXPECT_TRUE(HasDiagnostic(result->diagnostics, "safety.violation"));
}

TEST(SafetyFilterTest, AxSwarmsEllipsoidAvoidanceStillSeparatesTheHeadOnSwap) {
  SafetyParams params;
  params.avoidance = "ellipsoid";
  auto result = FilterShow(HeadOnSwap(), params);
  ASSERT_TRUE(result) << result.error().message;
  const VehiclePreset preset = *FindVehiclePreset("crazyflie-sim");
  const Sampled s = Sample(result->safe.show, preset);
  EXPECT_GE(s.min_envelope_distance, 1.0);
  EXPECT_EQ(result->stats.waypoint_violations, 0);
}

TEST(SafetyFilterTest, EllipsoidAvoidanceGivesBitIdenticalOutputWithOneAndTwoThreads) {
  SafetyParams params;
  params.avoidance = "ellipsoid";
  const ShowPlan plan = CrossingPlan(6, 1.5, 5.0);
  std::string one;
  std::string two;
  {
    tbb::global_control limit(tbb::global_control::max_allowed_parallelism, 1);
    auto result = FilterShow(plan, params);
    ASSERT_TRUE(result);
    one = TrajectoriesHash(result->safe.show);
  }
  {
    tbb::global_control limit(tbb::global_control::max_allowed_parallelism, 2);
    auto result = FilterShow(plan, params);
    ASSERT_TRUE(result);
    two = TrajectoriesHash(result->safe.show);
  }
  EXPECT_EQ(one, two);
}

TEST(SafetyFilterTest, AnUnknownAvoidanceModeIsRejectedByName) {
  SafetyParams params;
  params.avoidance = "magic";
  auto result = FilterShow(HeadOnSwap(), params);
  ASSERT_FALSE(result);
  EXPECT_EQ(result.error().code, ErrorCode::kInvalidParams);
  EXPECT_NE(result.error().message.find("avoidance"), std::string::npos);
}

TEST(SafetyFilterTest, InvalidParamsNameTheField) {
  SafetyParams params;
  params.first_constrained_step = 60;
  auto result = FilterShow(HeadOnSwap(), params);
  ASSERT_FALSE(result);
  EXPECT_EQ(result.error().code, ErrorCode::kInvalidParams);
  EXPECT_NE(result.error().message.find("first_constrained_step"), std::string::npos);
}

}  // namespace
}  // namespace swan::safety
