#include "core/simulate/quadrotor.h"

#include <gtest/gtest.h>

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

}  // namespace
}  // namespace swan::simulate
