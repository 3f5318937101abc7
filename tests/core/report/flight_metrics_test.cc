#include "core/report/flight_metrics.h"

#include <gtest/gtest.h>

#include "tests/core/simulate/test_shows.h"

namespace swan::report {
namespace {

using swan::testing::CircleDrone;
using swan::testing::ShowOf;

// The estimator refines to well below the log's 20 ms sample spacing.
constexpr double kLagToleranceS = 0.005;
constexpr double kDistanceToleranceM = 1e-4;

// A log that is the reference delayed by `delay_s` plus a fixed offset, logged at 50 Hz.
FlightLog DelayedLog(const Show& show, double delay_s, const Eigen::Vector3d& offset) {
  const double rate = 50.0;
  const int frames = static_cast<int>(show.duration_s * rate) + 1;
  FlightLog log = FlightLog::Make(frames, show.DroneCount(), rate, 0.0);
  for (int f = 0; f < frames; ++f) {
    for (int d = 0; d < show.DroneCount(); ++d) {
      const DroneTrack& drone = show.drones[static_cast<std::size_t>(d)];
      const double t = log.TimeOf(f) - delay_s;
      const bool airborne = drone.PhaseAt(t) != FlightPhase::kGround;
      log.SetPosition(f, d,
                      airborne ? Eigen::Vector3d(drone.path.Evaluate(t) + offset) : drone.pad_m);
      log.airborne[log.Index(f, d)] = airborne ? 1 : 0;
    }
  }
  return log;
}

Show TwoCircles() {
  return ShowOf({CircleDrone(Eigen::Vector3d(0.0, 0.0, 0.0), 1.0, 1.0, 10.0),
                 CircleDrone(Eigen::Vector3d(3.0, 0.0, 0.0), 1.0, 1.0, 10.0)},
                10.0)
      .show;
}

TEST(FlightMetricsTest, TheLagEstimatorRecoversAnInjectedDelay) {
  const Show show = TwoCircles();
  for (double delay : {0.0, 0.137, 0.3}) {
    auto lag = EstimateLag(show, DelayedLog(show, delay, Eigen::Vector3d::Zero()));
    ASSERT_TRUE(lag) << lag.error().message;
    EXPECT_NEAR(lag->lag_s, delay, kLagToleranceS) << "injected " << delay << " s";
    EXPECT_LT(lag->adjusted_rmse_m, 0.002);
    if (delay > 0.0) {
      EXPECT_GT(lag->rmse_m, 5.0 * lag->adjusted_rmse_m);
    }
  }
}

TEST(FlightMetricsTest, ALagAdjustedErrorKeepsAConstantOffset) {
  const Show show = TwoCircles();
  auto lag = EstimateLag(show, DelayedLog(show, 0.25, Eigen::Vector3d(0.0, 0.0, 0.04)));
  ASSERT_TRUE(lag);
  // During the takeoff a vertical offset looks partly like a shift in time, which biases the
  // least-squares lag a little.
  constexpr double kBiasedLagToleranceS = 0.02;
  EXPECT_NEAR(lag->lag_s, 0.25, kBiasedLagToleranceS);
  EXPECT_NEAR(lag->adjusted_rmse_m, 0.04, 0.002);
}

TEST(FlightMetricsTest, TheFootprintCheckFlagsAStagedCollision) {
  // Two drones take off 0.1 m apart and circle in step: their footprints (0.07 m radius) overlap.
  const Show show = ShowOf({CircleDrone(Eigen::Vector3d(0.0, 0.0, 0.0), 1.0, 1.0, 8.0),
                            CircleDrone(Eigen::Vector3d(0.1, 0.0, 0.0), 1.0, 1.0, 8.0),
                            CircleDrone(Eigen::Vector3d(5.0, 0.0, 0.0), 1.0, 1.0, 8.0)},
                           8.0)
                        .show;
  const FlightLog log = DelayedLog(show, 0.0, Eigen::Vector3d::Zero());
  auto metrics = ComputeFlightMetrics(show, log);
  ASSERT_TRUE(metrics) << metrics.error().message;
  EXPECT_GT(metrics->contact_count, 0);
  EXPECT_EQ(metrics->contact_pairs, 1);
  ASSERT_FALSE(metrics->contacts.empty());
  EXPECT_EQ(metrics->contacts.front().drone, 0);
  EXPECT_EQ(metrics->contacts.front().other_drone, 1);
  EXPECT_NEAR(metrics->min_distance_flown.distance_m, 0.1, kDistanceToleranceM);
  EXPECT_EQ(FindContacts(log, FootprintParams{}).size(),
            static_cast<std::size_t>(metrics->contact_count));
}

TEST(FlightMetricsTest, DronesWellApartHaveNoContactAndTheirDistancesAreReported) {
  const Show show = TwoCircles();
  const FlightLog log = DelayedLog(show, 0.0, Eigen::Vector3d::Zero());
  FlightMetricsParams params;
  params.envelope_xy_m = 1.5;
  params.envelope_z_m = 3.0;
  auto metrics = ComputeFlightMetrics(show, log, params);
  ASSERT_TRUE(metrics);
  EXPECT_EQ(metrics->contact_count, 0);
  // The two circles are rigid copies 3 m apart in x.
  EXPECT_NEAR(metrics->min_distance_flown.distance_m, 3.0, kDistanceToleranceM);
  EXPECT_NEAR(metrics->min_distance_reference.distance_m, 3.0, kDistanceToleranceM);
  EXPECT_NEAR(metrics->median_nn_distance_flown_m, 3.0, kDistanceToleranceM);
  EXPECT_NEAR(metrics->min_normalised_distance_flown, 2.0, 1e-3);
  // Speed: 1 m/s on the circle, slower during takeoff and the ramp.
  EXPECT_GT(metrics->mean_reference_speed_mps, 0.5);
  EXPECT_LT(metrics->mean_reference_speed_mps, 1.0);
  ASSERT_FALSE(metrics->figure3.empty());
  EXPECT_GE(metrics->figure3.back().normalised_time, 0.99);
}

TEST(FlightMetricsTest, MismatchedDroneCountsAreRejected) {
  const Show show = TwoCircles();
  FlightLog log = FlightLog::Make(10, 3, 50.0, 0.0);
  EXPECT_FALSE(ComputeFlightMetrics(show, log));
  EXPECT_FALSE(EstimateLag(show, log));
}

}  // namespace
}  // namespace swan::report
