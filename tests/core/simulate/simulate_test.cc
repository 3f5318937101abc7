#include "core/simulate/simulate.h"

#include <gtest/gtest.h>
#include <tbb/task_arena.h>

#include <algorithm>
#include <numbers>
#include <string>

#include "tests/core/simulate/test_shows.h"

namespace swan::simulate {
namespace {

using swan::testing::CircleDrone;
using swan::testing::ShowOf;

// A 1 m circle at 1 m/s (1 m/s^2 centripetal) tracked by the noiseless vehicle, measured against
// the delayed reference after takeoff and the speed ramp.
constexpr double kCircleToleranceM = 0.01;
// With the default estimate noise the error grows by a few millimetres at most.
constexpr double kNoisyCircleToleranceM = 0.015;
constexpr double kCircleDurationS = 12.0;
constexpr double kSettledAfterS = 6.0;

double MaxErrorAfter(const SafeShow& safe, const FlightLog& log, int drone, double after_s) {
  double worst = 0.0;
  for (int f = 0; f < log.frame_count; ++f) {
    const double t = log.TimeOf(f);
    const double command_time = t - log.command_latency_s;
    if (command_time < after_s || command_time > safe.show.duration_s) continue;
    const Eigen::Vector3d ref =
        safe.show.drones[static_cast<std::size_t>(drone)].path.Evaluate(command_time);
    worst = std::max(worst, (log.Position(f, drone) - ref).norm());
  }
  return worst;
}

TEST(SimulateTest, ACircleIsTrackedWithinTolerance) {
  const SafeShow safe = ShowOf(
      {CircleDrone(Eigen::Vector3d(1.0, 0.0, 0.0), 1.0, 1.0, kCircleDurationS)}, kCircleDurationS);
  SimulateParams params;
  params.command_latency_s = 0.0;
  params.position_noise_m = 0.0;
  params.velocity_noise_mps = 0.0;
  auto result = SimulateShow(safe, params);
  ASSERT_TRUE(result) << result.error().message;
  EXPECT_LT(MaxErrorAfter(safe, result->log, 0, kSettledAfterS), kCircleToleranceM);
}

TEST(SimulateTest, ANoisyDelayedCircleIsTrackedAgainstTheDelayedReference) {
  const SafeShow safe = ShowOf(
      {CircleDrone(Eigen::Vector3d(1.0, 0.0, 0.0), 1.0, 1.0, kCircleDurationS)}, kCircleDurationS);
  SimulateParams params;  // defaults: 0.3 s latency, noise on
  auto result = SimulateShow(safe, params);
  ASSERT_TRUE(result) << result.error().message;
  EXPECT_EQ(result->log.command_latency_s, 0.3);
  EXPECT_LT(MaxErrorAfter(safe, result->log, 0, kSettledAfterS), kNoisyCircleToleranceM);
  // Against the undelayed reference the error is large: the latency is real.
  const double t = 9.0;
  const int frame = static_cast<int>(t * result->log.rate_hz);
  EXPECT_GT((result->log.Position(frame, 0) - safe.show.drones[0].path.Evaluate(t)).norm(), 0.2);
}

TEST(SimulateTest, DronesOnTheGroundSitOnTheirPads) {
  // Drone 1 never flies: its only span is ground, so it must stay on its pad all show.
  swan::DroneTrack idle;
  idle.pad_m = {3.0, 0.0, 0.0};
  idle.path = PiecewisePolynomial::Constant(Eigen::Vector3d(3.0, 0.0, 0.0), 0.0, 6.0, 5);
  const SafeShow safe =
      ShowOf({CircleDrone(Eigen::Vector3d(0.0, 0.0, 0.0), 0.5, 0.5, 6.0), idle}, 6.0);
  auto result = SimulateShow(safe, SimulateParams{});
  ASSERT_TRUE(result) << result.error().message;
  const FlightLog& log = result->log;
  for (int f = 0; f < log.frame_count; ++f) {
    EXPECT_FALSE(log.Airborne(f, 1));
    EXPECT_EQ(log.Position(f, 1), Eigen::Vector3d(3.0, 0.0, 0.0));
  }
  // Drone 0 waits for its delayed takeoff on the pad, then flies.
  EXPECT_FALSE(log.Airborne(0, 0));
  EXPECT_TRUE(log.Airborne(log.frame_count / 2, 0));
  EXPECT_GT(log.Position(log.frame_count / 2, 0).z(), 0.9);
}

TEST(SimulateTest, TheLogIsBitIdenticalWithAnyThreadCount) {
  std::vector<swan::DroneTrack> drones;
  for (int i = 0; i < 6; ++i) {
    drones.push_back(CircleDrone(Eigen::Vector3d(2.0 * i, 0.0, 0.0), 0.5, 0.5, 5.0));
  }
  const SafeShow safe = ShowOf(drones, 5.0);
  SimulateParams params;
  params.seed = 42;
  auto parallel = SimulateShow(safe, params);
  ASSERT_TRUE(parallel);
  Expected<SimulateResult> serial = MakeError(ErrorCode::kInternal, "not run");
  tbb::task_arena(1).execute([&] { serial = SimulateShow(safe, params); });
  ASSERT_TRUE(serial);
  EXPECT_EQ(parallel->log.positions_m, serial->log.positions_m);
  params.seed = 43;
  auto other = SimulateShow(safe, params);
  ASSERT_TRUE(other);
  EXPECT_NE(parallel->log.positions_m, other->log.positions_m);
}

bool HasDiagnostic(const SimulateResult& result, const std::string& code) {
  return std::any_of(result.diagnostics.begin(), result.diagnostics.end(),
                     [&code](const Diagnostic& d) { return d.code == code; });
}

TEST(SimulateTest, AFeasibleShowDoesNotSaturateTheController) {
  const SafeShow safe = ShowOf(
      {CircleDrone(Eigen::Vector3d(1.0, 0.0, 0.0), 1.0, 1.0, kCircleDurationS)}, kCircleDurationS);
  auto result = SimulateShow(safe, SimulateParams{});
  ASSERT_TRUE(result) << result.error().message;
  EXPECT_FALSE(HasDiagnostic(*result, "simulate.saturated"));
}

TEST(SimulateTest, AnInfeasibleShowWithNoisyEstimatesStaysNearItsAltitudeAndIsFlagged) {
  // After a 3 s rise to 1 m: +-0.5 m at 2 Hz (79 m/s^2 peaks, eight times the vehicle's).
  constexpr double kDurationS = 20.0;
  constexpr double kTopM = 1.5;
  constexpr double kAllowedOvershootM = 0.25;
  const double w = 2.0 * std::numbers::pi * 2.0;
  auto motion = [w](double t) {
    if (t < 3.0) return swan::testing::Rise(Eigen::Vector3d::Zero(), 1.0, 3.0, t);
    const double u = t - 3.0;
    return swan::testing::MotionSample{Eigen::Vector3d(0.0, 0.0, 1.0 + 0.5 * std::sin(w * u)),
                                       Eigen::Vector3d(0.0, 0.0, 0.5 * w * std::cos(w * u)),
                                       Eigen::Vector3d(0.0, 0.0, -0.5 * w * w * std::sin(w * u))};
  };
  swan::DroneTrack drone;
  drone.path = swan::testing::QuinticPath(motion, kDurationS, 0.02);
  drone.phases = {{0.0, 3.0, FlightPhase::kTakeoff}, {3.0, kDurationS, FlightPhase::kActive}};
  const SafeShow safe = ShowOf({drone}, kDurationS);
  for (double velocity_noise : {0.01, 0.1, 1.0}) {
    SimulateParams params;
    params.velocity_noise_mps = velocity_noise;
    auto result = SimulateShow(safe, params);
    ASSERT_TRUE(result) << result.error().message;
    double top = 0.0;
    for (int f = 0; f < result->log.frame_count; ++f) {
      top = std::max(top, result->log.Position(f, 0).z());
    }
    EXPECT_LT(top, kTopM + kAllowedOvershootM) << velocity_noise;
    EXPECT_TRUE(HasDiagnostic(*result, "simulate.saturated")) << velocity_noise;
  }
}

TEST(SimulateTest, ALogRateThatDoesNotDivideThePhysicsRateIsRejected) {
  SimulateParams params;
  params.log_rate_hz = 33;
  const auto ok = params.Validate();
  ASSERT_FALSE(ok);
  EXPECT_EQ(ok.error().code, ErrorCode::kInvalidParams);
  EXPECT_NE(ok.error().message.find("log_rate_hz"), std::string::npos);
}

}  // namespace
}  // namespace swan::simulate
