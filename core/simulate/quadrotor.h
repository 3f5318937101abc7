// A first-principles rigid-body quadrotor (a Crazyflie 2.x class vehicle) and a geometric SE(3)
// tracking controller for it.
//
// Frames: world is DESIGN.md §5 (z up, metres); the body frame has x forward, y left, z along the
// rotor axes. The attitude q rotates body vectors into the world frame. Angular rates are in the
// body frame, rad/s; rotor speeds in revolutions per minute (the unit the thrust and torque
// coefficients are identified in).
//
// Dynamics (Mahony, Kumar, Corke 2012, "Multirotor aerial vehicles", eqs. 2-4):
//   p' = v,   m v' = R (0, 0, sum_i f_i) - m g e_z,   q' = 1/2 q (x) (0, w),
//   J w' = tau - w x J w,   f_i = KF rpm_i^2,   tau_z = sum_i s_i KM rpm_i^2,
//   rpm_i' = (rpm_cmd_i - rpm_i) / tau_motor            (first-order motor response),
// integrated with the classical fourth-order Runge-Kutta method, the quaternion renormalised after
// each step. Below z = 0 the ground holds the vehicle: it rests level and still on the floor.
#pragma once

#include <Eigen/Core>
#include <Eigen/Geometry>
#include <array>

namespace swan::simulate {

struct QuadrotorModel {
  double mass_kg = 0.0;
  Eigen::Vector3d inertia_kgm2 = Eigen::Vector3d::Zero();  // principal moments (diagonal J)
  // Rotor i sits at (arm_xy_m * sx_i, arm_xy_m * sy_i, 0) in the body frame: the "X" layout with
  // every rotor arm_xy_m from the x and y axes.
  double arm_xy_m = 0.0;
  double thrust_coefficient_n_per_rpm2 = 0.0;   // KF
  double torque_coefficient_nm_per_rpm2 = 0.0;  // KM
  double motor_time_constant_up_s = 0.0;        // first-order response while spinning up
  double motor_time_constant_down_s = 0.0;      // ... and while spinning down
  double min_rpm = 0.0;                         // the slowest a spinning motor turns (idle)
  double max_rpm = 0.0;

  // The Crazyflie 2.1 constants, each with its source in quadrotor.cc.
  static QuadrotorModel Crazyflie();

  [[nodiscard]] double HoverRpm() const;
  [[nodiscard]] double MaxThrustN() const;  // all four rotors at max_rpm
};

struct QuadrotorState {
  Eigen::Vector3d position_m = Eigen::Vector3d::Zero();
  Eigen::Vector3d velocity_mps = Eigen::Vector3d::Zero();
  Eigen::Quaterniond attitude = Eigen::Quaterniond::Identity();
  Eigen::Vector3d body_rate_radps = Eigen::Vector3d::Zero();
  Eigen::Vector4d rotor_rpm = Eigen::Vector4d::Zero();
};

// Advances `state` by dt_s with the rotor speed commands held constant (each clamped to
// [0, max_rpm]). dt_s > 0.
void StepQuadrotor(const QuadrotorModel& model, const Eigen::Vector4d& rpm_command, double dt_s,
                   QuadrotorState& state);

// Rotor forces (N) for the wrench [collective thrust N, body moments Nm] through
// `allocation_inverse` (whose first column must be uniform: thrust spread evenly), desaturated
// into [force_min_n, force_max_n] as GeometricController describes: the collective thrust
// (clamped to 4 force_min_n .. 4 force_max_n) exactly, the roll/pitch moments scaled by one common
// factor in [0, 1], the yaw moment by another. Exposed for tests.
// `saturated`, when given, is set to whether anything had to give way.
Eigen::Vector4d AllocateRotorForces(const Eigen::Matrix4d& allocation_inverse,
                                    const Eigen::Vector4d& wrench, double force_min_n,
                                    double force_max_n, bool* saturated = nullptr);

// A reference the controller tracks: position, velocity, acceleration (world frame), yaw.
struct TrackingSetpoint {
  Eigen::Vector3d position_m = Eigen::Vector3d::Zero();
  Eigen::Vector3d velocity_mps = Eigen::Vector3d::Zero();
  Eigen::Vector3d accel_mps2 = Eigen::Vector3d::Zero();
  double yaw_rad = 0.0;
};

struct ControllerGains {
  // Position loop: natural frequency and damping ratio of the closed-loop error dynamics,
  // per axis (x, y, z). Gains are mass * wn^2 and mass * 2 zeta wn.
  Eigen::Vector3d position_wn_radps = Eigen::Vector3d(4.0, 4.0, 5.0);
  double position_damping = 0.9;
  // Attitude loop: the same, per body axis; gains are J wn^2 and J 2 zeta wn.
  Eigen::Vector3d attitude_wn_radps = Eigen::Vector3d(30.0, 30.0, 12.0);
  double attitude_damping = 0.9;
  // The commanded thrust direction stays within this angle of vertical.
  double max_tilt_rad = 0.6;
  // Bound on the commanded vertical acceleration (net of gravity), the same upwards and
  // downwards. The vehicle can push up harder than it can pull down (its motors idle at a
  // minimum speed), so an unbounded command that saturates on both sides (an infeasible
  // reference) would rectify into a steady climb. The constructor lowers it to what the rotors
  // can give while keeping thrust headroom for the attitude loop.
  double max_vertical_accel_mps2 = 4.0;
};

// The geometric tracking controller on SE(3) of Lee, Leok, McClamroch (2010), "Geometric
// tracking control of a quadrotor UAV on SE(3)", eqs. 11-16 (as used by Mellinger & Kumar 2011
// for the Crazyflie), acting on an estimated state. Returns rotor speed commands (rpm).
//
// Saturation (what keeps it stable when the reference asks more than the vehicle can give, or the
// estimate is noisy): the commanded acceleration is bounded, feedback first (the PD term gets
// the whole budget it needs, the reference's feedforward what is left), vertically by
// max_vertical_accel_mps2 in both directions and horizontally by the tilt limit. That keeps the
// collective thrust inside the rotors' range with headroom, so the mixer keeps it as commanded and
// scales the roll/pitch moments down together (keeping their direction) until they fit around
// it; the yaw moment, the weakest axis, gets what is left. Clamping each rotor on its own instead
// drops the attitude moments exactly when the rotors saturate (the vehicle tumbles), and lifting
// the collective thrust to make room for moments turns estimate noise into a steady climb.
class GeometricController {
 public:
  GeometricController(const QuadrotorModel& model, const ControllerGains& gains);

  // `saturated`, when given, is set to whether any bound acted: the acceleration command, the
  // tilt limit or the mixer's desaturation (the reference asked more than the vehicle gives).
  [[nodiscard]] Eigen::Vector4d Control(const QuadrotorState& estimate,
                                        const TrackingSetpoint& setpoint,
                                        bool* saturated = nullptr) const;

 private:
  QuadrotorModel model_;
  ControllerGains gains_;
  Eigen::Vector3d kp_, kv_, kr_, kw_;
  double max_vertical_accel_mps2_ = 0.0;
  double rotor_force_min_n_ = 0.0;
  double rotor_force_max_n_ = 0.0;
  // Maps rotor thrusts (N) to [collective thrust N, body torques Nm] and back.
  Eigen::Matrix4d allocation_inverse_;
};

}  // namespace swan::simulate
