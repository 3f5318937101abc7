#include "core/simulate/quadrotor.h"

#include <gtest/gtest.h>

#include <cmath>
#include <functional>
#include <numbers>

#include "core/common/rng.h"
#include "core/model/vehicle_preset.h"

namespace swan::simulate {
namespace {

constexpr double kPhysicsDt = 1.0 / 500.0;
// A noiseless hover must settle to within a millimetre.
constexpr double kHoverToleranceM = 1e-3;

void Fly(const GeometricController& controller, const QuadrotorModel& model,
         const TrackingSetpoint& setpoint, double seconds, QuadrotorState& state) {
  const int steps = static_cast<int>(seconds / kPhysicsDt);
  for (int i = 0; i < steps; ++i) {
    StepQuadrotor(model, controller.Control(state, setpoint), kPhysicsDt, state);
  }
}

TEST(QuadrotorTest, HoverRotorSpeedBalancesGravity) {
  const QuadrotorModel model = QuadrotorModel::Crazyflie();
  QuadrotorState state;
  state.position_m = {0.0, 0.0, 1.0};
  state.rotor_rpm.setConstant(model.HoverRpm());
  for (int i = 0; i < 500; ++i) {
    StepQuadrotor(model, Eigen::Vector4d::Constant(model.HoverRpm()), kPhysicsDt, state);
  }
  EXPECT_NEAR(state.position_m.z(), 1.0, 1e-9);
  EXPECT_NEAR(state.body_rate_radps.norm(), 0.0, 1e-9);
  // The Crazyflie lifts about twice its weight.
  EXPECT_GT(model.MaxThrustN(), 1.8 * model.mass_kg * kGravityMps2);
}

TEST(QuadrotorTest, HoverHoldsPositionAfterADisturbance) {
  const QuadrotorModel model = QuadrotorModel::Crazyflie();
  const GeometricController controller(model, ControllerGains{});
  QuadrotorState state;
  state.position_m = {0.3, -0.2, 0.8};
  state.velocity_mps = {0.5, 0.2, -0.3};
  state.attitude =
      Eigen::Quaterniond(Eigen::AngleAxisd(0.3, Eigen::Vector3d(1, 1, 0).normalized()));
  state.body_rate_radps = {1.0, -2.0, 0.5};
  state.rotor_rpm.setConstant(model.HoverRpm());
  TrackingSetpoint hover;
  hover.position_m = {0.0, 0.0, 1.0};
  Fly(controller, model, hover, 5.0, state);
  EXPECT_LT((state.position_m - hover.position_m).norm(), kHoverToleranceM);
  EXPECT_LT(state.velocity_mps.norm(), kHoverToleranceM);
  // ... and keeps holding it.
  Fly(controller, model, hover, 5.0, state);
  EXPECT_LT((state.position_m - hover.position_m).norm(), kHoverToleranceM);
  EXPECT_NEAR(state.attitude.angularDistance(Eigen::Quaterniond::Identity()), 0.0, 1e-3);
}

TEST(QuadrotorTest, AVehicleWithoutThrustFallsToTheFloorAndRestsThere) {
  const QuadrotorModel model = QuadrotorModel::Crazyflie();
  QuadrotorState state;
  state.position_m = {0.0, 0.0, 0.5};
  for (int i = 0; i < 1000; ++i) StepQuadrotor(model, Eigen::Vector4d::Zero(), kPhysicsDt, state);
  EXPECT_EQ(state.position_m.z(), 0.0);
  EXPECT_EQ(state.velocity_mps.norm(), 0.0);
}

Eigen::Matrix4d AllocationInverse(const QuadrotorModel& model) {
  // Columns: rotor forces per unit collective thrust, roll, pitch and yaw moment (the layout of
  // quadrotor.cc: front-right, back-right, back-left, front-left; diagonals spin alike).
  Eigen::Matrix4d allocation;
  const double a = model.arm_xy_m;
  const double k = model.torque_coefficient_nm_per_rpm2 / model.thrust_coefficient_n_per_rpm2;
  allocation << 1, 1, 1, 1,  //
      -a, -a, a, a,          //
      -a, a, a, -a,          //
      k, -k, k, -k;
  return allocation.inverse();
}

TEST(QuadrotorTest, TheMixerKeepsThrustAndMomentDirectionWhenRotorsSaturate) {
  const QuadrotorModel model = QuadrotorModel::Crazyflie();
  const Eigen::Matrix4d inverse = AllocationInverse(model);
  const Eigen::Matrix4d allocation = inverse.inverse();
  const double kf = model.thrust_coefficient_n_per_rpm2;
  const double f_min = kf * model.min_rpm * model.min_rpm;
  const double f_max = kf * model.max_rpm * model.max_rpm;
  const double hover = model.mass_kg * kGravityMps2;
  // Within range the wrench is met exactly.
  const Eigen::Vector4d gentle(hover, 1e-4, -2e-4, 1e-5);
  EXPECT_LT((allocation * AllocateRotorForces(inverse, gentle, f_min, f_max) - gentle).norm(),
            1e-12);
  // Far outside it: the thrust is kept, roll and pitch shrink together, yaw gives way first.
  const Eigen::Vector4d violent(hover, 0.02, -0.01, 0.01);
  const Eigen::Vector4d f = AllocateRotorForces(inverse, violent, f_min, f_max);
  EXPECT_GE(f.minCoeff(), f_min);
  EXPECT_LE(f.maxCoeff(), f_max);
  const Eigen::Vector4d met = allocation * f;
  EXPECT_NEAR(met(0), hover, 1e-12);
  EXPECT_NEAR(met(1) / met(2), violent(1) / violent(2), 1e-9);
  EXPECT_GT(met(1), 0.0);
  EXPECT_NEAR(met(3), 0.0, 1e-12);
}

// An infeasible reference, tracked with noisy estimates: how far the vehicle strays.
struct Excursion {
  double max_z_m = 0.0;
  double max_xy_m = 0.0;  // from the origin
};

Excursion FlyNoisy(const std::function<TrackingSetpoint(double)>& reference, double seconds,
                   double position_noise_m, double velocity_noise_mps) {
  const QuadrotorModel model = QuadrotorModel::Crazyflie();
  const GeometricController controller(model, ControllerGains{});
  QuadrotorState state;
  state.position_m = reference(0.0).position_m;
  state.rotor_rpm.setConstant(model.HoverRpm());
  Rng rng(7);
  Excursion out;
  const int steps = static_cast<int>(seconds / kPhysicsDt);
  for (int i = 0; i < steps; ++i) {
    QuadrotorState estimate = state;
    for (int a = 0; a < 3; ++a) {
      estimate.position_m[a] += rng.Normal(0.0, position_noise_m);
      estimate.velocity_mps[a] += rng.Normal(0.0, velocity_noise_mps);
    }
    StepQuadrotor(model, controller.Control(estimate, reference(i * kPhysicsDt)), kPhysicsDt,
                  state);
    out.max_z_m = std::max(out.max_z_m, state.position_m.z());
    out.max_xy_m = std::max(out.max_xy_m, state.position_m.head<2>().norm());
  }
  return out;
}

// Both references below reach 1.8 m at most; an unbounded acceleration command saturating the
// rotors on both sides climbed to 3.3-4.2 m without noise and to 23 m with 1 m/s velocity noise.
constexpr double kReferenceTopM = 1.8;
constexpr double kAllowedOvershootM = 0.25;

TEST(QuadrotorTest, AnInfeasibleVerticalReferenceWithNoisyEstimatesDoesNotClimbAway) {
  // 0.8 m at 1.5 Hz: a peak acceleration of 71 m/s^2, seven times what the vehicle can give.
  const double w = 2.0 * std::numbers::pi * 1.5;
  auto bounce = [w](double t) {
    TrackingSetpoint s;
    s.position_m = {0.0, 0.0, 1.0 + 0.8 * std::sin(w * t)};
    s.velocity_mps = {0.0, 0.0, 0.8 * w * std::cos(w * t)};
    s.accel_mps2 = {0.0, 0.0, -0.8 * w * w * std::sin(w * t)};
    return s;
  };
  for (double velocity_noise : {0.0, 0.01, 0.1, 1.0}) {
    const Excursion e = FlyNoisy(bounce, 20.0, 0.002, velocity_noise);
    EXPECT_LT(e.max_z_m, kReferenceTopM + kAllowedOvershootM) << velocity_noise;
    EXPECT_LT(e.max_xy_m, 1.0) << velocity_noise;
  }
}

TEST(QuadrotorTest, AnInfeasibleThreeDimensionalReferenceKeepsTheVehicleNearIt) {
  // A Lissajous figure at up to 9 m/s and 60 m/s^2 within +-1.5 m, 0.2..1.8 m. The vehicle falls
  // behind and cuts across it; with 1 m/s velocity noise it wanders up to 3.6 m from the centre.
  constexpr double kMaxFigureExcursionM = 4.0;
  const double w = 2.0 * std::numbers::pi;
  auto figure = [w](double t) {
    TrackingSetpoint s;
    s.position_m = {1.5 * std::sin(w * t), 1.5 * std::cos(1.3 * w * t),
                    1.0 + 0.8 * std::sin(2.0 * w * t)};
    s.velocity_mps = {1.5 * w * std::cos(w * t), -1.95 * w * std::sin(1.3 * w * t),
                      1.6 * w * std::cos(2.0 * w * t)};
    s.accel_mps2 = {-1.5 * w * w * std::sin(w * t), -2.535 * w * w * std::cos(1.3 * w * t),
                    -3.2 * w * w * std::sin(2.0 * w * t)};
    return s;
  };
  for (double velocity_noise : {0.0, 0.1, 1.0}) {
    const Excursion e = FlyNoisy(figure, 20.0, 0.002, velocity_noise);
    EXPECT_LT(e.max_z_m, kReferenceTopM + kAllowedOvershootM) << velocity_noise;
    EXPECT_LT(e.max_xy_m, kMaxFigureExcursionM) << velocity_noise;
  }
}

}  // namespace
}  // namespace swan::simulate
