#include "core/simulate/quadrotor.h"

#include <algorithm>
#include <cmath>

#include "core/model/vehicle_preset.h"

namespace swan::simulate {
namespace {

using Vector17d = Eigen::Matrix<double, 17, 1>;

// Rotor layout of the Crazyflie's "X" frame, in the order front-right, back-right, back-left,
// front-left: signs of the body x and y offsets, and the sign of each rotor's reaction torque
// about body z (diagonal rotors spin the same way).
constexpr std::array<double, 4> kRotorSx = {1.0, -1.0, -1.0, 1.0};
constexpr std::array<double, 4> kRotorSy = {-1.0, -1.0, 1.0, 1.0};
constexpr std::array<double, 4> kRotorSpin = {1.0, -1.0, 1.0, -1.0};

// State vector layout: p (0..2), v (3..5), q = (w, x, y, z) (6..9), body rates (10..12),
// rotor rpm (13..16).
Vector17d Pack(const QuadrotorState& s) {
  Vector17d x;
  x.segment<3>(0) = s.position_m;
  x.segment<3>(3) = s.velocity_mps;
  x(6) = s.attitude.w();
  x(7) = s.attitude.x();
  x(8) = s.attitude.y();
  x(9) = s.attitude.z();
  x.segment<3>(10) = s.body_rate_radps;
  x.segment<4>(13) = s.rotor_rpm;
  return x;
}

void Unpack(const Vector17d& x, QuadrotorState& s) {
  s.position_m = x.segment<3>(0);
  s.velocity_mps = x.segment<3>(3);
  s.attitude = Eigen::Quaterniond(x(6), x(7), x(8), x(9)).normalized();
  s.body_rate_radps = x.segment<3>(10);
  s.rotor_rpm = x.segment<4>(13);
}

Vector17d Derivative(const QuadrotorModel& m, const Eigen::Vector4d& rpm_cmd, const Vector17d& x) {
  const Eigen::Quaterniond q = Eigen::Quaterniond(x(6), x(7), x(8), x(9)).normalized();
  const Eigen::Vector3d w = x.segment<3>(10);
  const Eigen::Vector4d rpm = x.segment<4>(13);
  const Eigen::Vector4d rpm2 = rpm.array().square();
  const Eigen::Vector4d f = m.thrust_coefficient_n_per_rpm2 * rpm2;
  Eigen::Vector3d torque = Eigen::Vector3d::Zero();
  for (int i = 0; i < 4; ++i) {
    const auto k = static_cast<std::size_t>(i);
    // r x (0, 0, f) = (y f, -x f, 0), plus the rotor's reaction torque about z.
    torque.x() += m.arm_xy_m * kRotorSy[k] * f(i);
    torque.y() -= m.arm_xy_m * kRotorSx[k] * f(i);
    torque.z() += kRotorSpin[k] * m.torque_coefficient_nm_per_rpm2 * rpm2(i);
  }
  Vector17d dx;
  dx.segment<3>(0) = x.segment<3>(3);
  dx.segment<3>(3) =
      q * Eigen::Vector3d(0.0, 0.0, f.sum() / m.mass_kg) - Eigen::Vector3d(0.0, 0.0, kGravityMps2);
  // q' = 1/2 q (x) (0, w): scalar part -qv.w, vector part qw w + qv x w.
  const Eigen::Vector3d qv(x(7), x(8), x(9));
  dx(6) = -0.5 * qv.dot(w);
  dx.segment<3>(7) = 0.5 * (x(6) * w + qv.cross(w));
  const Eigen::Vector3d jw = m.inertia_kgm2.cwiseProduct(w);
  dx.segment<3>(10) = (torque - w.cross(jw)).cwiseQuotient(m.inertia_kgm2);
  for (int i = 0; i < 4; ++i) {
    const double tau =
        rpm_cmd(i) > rpm(i) ? m.motor_time_constant_up_s : m.motor_time_constant_down_s;
    dx(13 + i) = (rpm_cmd(i) - rpm(i)) / tau;
  }
  return dx;
}

Eigen::Vector3d Vee(const Eigen::Matrix3d& s) { return {s(2, 1), s(0, 2), s(1, 0)}; }

}  // namespace

QuadrotorModel QuadrotorModel::Crazyflie() {
  QuadrotorModel m;
  // 27 g: Bitcraze's Crazyflie 2.1 datasheet; Crazyflow constants.py (reference report §3).
  m.mass_kg = 0.027;
  // Principal moments of inertia from the Crazyflie 2.x URDF used by Crazyflow and
  // gym-pybullet-drones (cf2x.urdf), reference report §3.
  m.inertia_kgm2 = Eigen::Vector3d(2.3951e-5, 2.3951e-5, 3.2347e-5);
  // Rotors 0.0325 sqrt(2) m from the centre (reference report §3): 92 mm motor-to-motor diagonal.
  m.arm_xy_m = 0.0325;
  // KF = 3.16e-10 N/rpm^2 and KM = 7.94e-12 Nm/rpm^2: Crazyflow's analytical physics and
  // cf2x.urdf (reference report §3).
  m.thrust_coefficient_n_per_rpm2 = 3.16e-10;
  m.torque_coefficient_nm_per_rpm2 = 7.94e-12;
  // First-order rotor response: 12.5 ms up, 25 ms down, the rotor time constants of the
  // RotorS / CrazyS Crazyflie 2 model (Silano et al. 2018, "CrazyS").
  m.motor_time_constant_up_s = 0.0125;
  m.motor_time_constant_down_s = 0.025;
  // Crazyflow's PWM-to-rpm map rpm = 4070.3 + 0.2685 PWM over the PWM range 20000..65535
  // (reference report §3).
  m.min_rpm = 4070.3 + 0.2685 * 20000.0;
  m.max_rpm = 4070.3 + 0.2685 * 65535.0;
  return m;
}

double QuadrotorModel::HoverRpm() const {
  return std::sqrt(mass_kg * kGravityMps2 / (4.0 * thrust_coefficient_n_per_rpm2));
}

double QuadrotorModel::MaxThrustN() const {
  return 4.0 * thrust_coefficient_n_per_rpm2 * max_rpm * max_rpm;
}

void StepQuadrotor(const QuadrotorModel& model, const Eigen::Vector4d& rpm_command, double dt_s,
                   QuadrotorState& state) {
  const Eigen::Vector4d cmd = rpm_command.cwiseMax(0.0).cwiseMin(model.max_rpm);
  const Vector17d x = Pack(state);
  const Vector17d k1 = Derivative(model, cmd, x);
  const Vector17d k2 = Derivative(model, cmd, x + 0.5 * dt_s * k1);
  const Vector17d k3 = Derivative(model, cmd, x + 0.5 * dt_s * k2);
  const Vector17d k4 = Derivative(model, cmd, x + dt_s * k3);
  Unpack(x + (dt_s / 6.0) * (k1 + 2.0 * k2 + 2.0 * k3 + k4), state);
  if (state.position_m.z() < 0.0) {
    // The floor: no penetration; a vehicle pressed onto it rests level and still.
    state.position_m.z() = 0.0;
    if (state.velocity_mps.z() < 0.0) {
      state.velocity_mps.setZero();
      state.attitude = Eigen::Quaterniond::Identity();
      state.body_rate_radps.setZero();
    }
  }
}

Eigen::Vector4d AllocateRotorForces(const Eigen::Matrix4d& allocation_inverse,
                                    const Eigen::Vector4d& wrench, double force_min_n,
                                    double force_max_n, bool* saturated) {
  // The rotor forces split into a collective part (the same on every rotor), a roll/pitch part
  // and a yaw part.
  const Eigen::Vector4d collective = allocation_inverse.col(0) * wrench(0);
  Eigen::Vector4d roll_pitch =
      allocation_inverse.col(1) * wrench(1) + allocation_inverse.col(2) * wrench(2);
  const Eigen::Vector4d yaw = allocation_inverse.col(3) * wrench(3);
  // 1. The collective thrust stays as commanded (within the rotors' range).
  const double shift = std::clamp(collective.mean(), force_min_n, force_max_n);
  // 2. Roll/pitch moments are scaled down, keeping their direction, until they fit around it.
  double roll_pitch_share = 1.0;
  for (int i = 0; i < 4; ++i) {
    if (roll_pitch(i) > 0.0)
      roll_pitch_share = std::min(roll_pitch_share, (force_max_n - shift) / roll_pitch(i));
    if (roll_pitch(i) < 0.0)
      roll_pitch_share = std::min(roll_pitch_share, (force_min_n - shift) / roll_pitch(i));
  }
  const Eigen::Vector4d base = roll_pitch_share * roll_pitch.array() + shift;
  // 3. The yaw moment gets the largest share in [0, 1] that keeps every rotor in range.
  double yaw_share = 1.0;
  for (int i = 0; i < 4; ++i) {
    if (yaw(i) > 0.0) yaw_share = std::min(yaw_share, (force_max_n - base(i)) / yaw(i));
    if (yaw(i) < 0.0) yaw_share = std::min(yaw_share, (force_min_n - base(i)) / yaw(i));
  }
  yaw_share = std::max(yaw_share, 0.0);
  if (saturated != nullptr) {
    *saturated = collective.mean() < force_min_n || collective.mean() > force_max_n ||
                 roll_pitch_share < 1.0 || yaw_share < 1.0;
  }
  return (base + yaw_share * yaw).cwiseMax(force_min_n).cwiseMin(force_max_n);
}

GeometricController::GeometricController(const QuadrotorModel& model, const ControllerGains& gains)
    : model_(model), gains_(gains) {
  const Eigen::Vector3d wp = gains.position_wn_radps;
  const Eigen::Vector3d wa = gains.attitude_wn_radps;
  kp_ = model.mass_kg * wp.cwiseProduct(wp);
  kv_ = model.mass_kg * 2.0 * gains.position_damping * wp;
  kr_ = model.inertia_kgm2.cwiseProduct(wa.cwiseProduct(wa));
  kw_ = model.inertia_kgm2.cwiseProduct(2.0 * gains.attitude_damping * wa);
  Eigen::Matrix4d allocation;
  for (int i = 0; i < 4; ++i) {
    const auto k = static_cast<std::size_t>(i);
    allocation(0, i) = 1.0;
    allocation(1, i) = model.arm_xy_m * kRotorSy[k];
    allocation(2, i) = -model.arm_xy_m * kRotorSx[k];
    allocation(3, i) =
        kRotorSpin[k] * model.torque_coefficient_nm_per_rpm2 / model.thrust_coefficient_n_per_rpm2;
  }
  allocation_inverse_ = allocation.inverse();
  const double kf = model.thrust_coefficient_n_per_rpm2;
  rotor_force_min_n_ = kf * model.min_rpm * model.min_rpm;
  rotor_force_max_n_ = kf * model.max_rpm * model.max_rpm;
  // The vertical bound may use this share of the smaller of the up and down ranges of the
  // collective thrust; the rest is headroom in which the rotors can still make attitude moments.
  constexpr double kVerticalRangeShare = 0.8;
  const double down_range = kGravityMps2 - 4.0 * rotor_force_min_n_ / model.mass_kg;
  const double up_range = 4.0 * rotor_force_max_n_ / model.mass_kg - kGravityMps2;
  max_vertical_accel_mps2_ =
      std::clamp(gains.max_vertical_accel_mps2, 0.0,
                 kVerticalRangeShare * std::max(0.0, std::min(down_range, up_range)));
}

Eigen::Vector4d GeometricController::Control(const QuadrotorState& estimate,
                                             const TrackingSetpoint& setpoint,
                                             bool* saturated) const {
  const double m = model_.mass_kg;
  // Lee et al. eq. 11 (z up): the desired force is m (a_fb + a_d + g) with the PD feedback
  // a_fb = -(kp ep + kv ev) / m and the reference's feedforward acceleration a_d; both are
  // bounded here, feedback first (see the header).
  const Eigen::Vector3d ep = estimate.position_m - setpoint.position_m;
  const Eigen::Vector3d ev = estimate.velocity_mps - setpoint.velocity_mps;
  const Eigen::Vector3d feedback = (-kp_.cwiseProduct(ep) - kv_.cwiseProduct(ev)) / m;
  const Eigen::Vector3d& feedforward = setpoint.accel_mps2;
  const double vertical_max = max_vertical_accel_mps2_;
  const double feedback_z = std::clamp(feedback.z(), -vertical_max, vertical_max);
  const double feedforward_z_max = vertical_max - std::abs(feedback_z);
  const double accel_z =
      feedback_z + std::clamp(feedforward.z(), -feedforward_z_max, feedforward_z_max);
  // The horizontal budget keeps the thrust direction within max_tilt of vertical.
  const double horizontal_max = (kGravityMps2 + accel_z) * std::tan(gains_.max_tilt_rad);
  auto limit = [](Eigen::Vector2d v, double max_norm) {
    const double norm = v.norm();
    if (norm > max_norm) v *= max_norm / norm;
    return v;
  };
  const Eigen::Vector2d feedback_xy = limit(feedback.head<2>(), horizontal_max);
  const Eigen::Vector2d accel_xy =
      feedback_xy +
      limit(feedforward.head<2>(), std::max(0.0, horizontal_max - feedback_xy.norm()));
  const Eigen::Vector3d force =
      m * Eigen::Vector3d(accel_xy.x(), accel_xy.y(), kGravityMps2 + accel_z);

  // Eq. 12-14: the desired attitude from the force direction and the yaw.
  const Eigen::Vector3d b3 = force.normalized();
  const Eigen::Vector3d b1c(std::cos(setpoint.yaw_rad), std::sin(setpoint.yaw_rad), 0.0);
  const Eigen::Vector3d b2 = b3.cross(b1c).normalized();
  Eigen::Matrix3d rd;
  rd.col(0) = b2.cross(b3);
  rd.col(1) = b2;
  rd.col(2) = b3;
  const Eigen::Matrix3d r = estimate.attitude.toRotationMatrix();
  const double thrust = force.dot(r.col(2));

  // Eq. 15-16: attitude error on SO(3) and the moment (desired body rate taken as zero).
  const Eigen::Vector3d er = 0.5 * Vee(rd.transpose() * r - r.transpose() * rd);
  const Eigen::Vector3d& w = estimate.body_rate_radps;
  const Eigen::Vector3d moment =
      -kr_.cwiseProduct(er) - kw_.cwiseProduct(w) + w.cross(model_.inertia_kgm2.cwiseProduct(w));

  const Eigen::Vector4d wrench(thrust, moment.x(), moment.y(), moment.z());
  bool mixer_saturated = false;
  const Eigen::Vector4d rotor_force = AllocateRotorForces(
      allocation_inverse_, wrench, rotor_force_min_n_, rotor_force_max_n_, &mixer_saturated);
  if (saturated != nullptr) {
    const Eigen::Vector3d unbounded(feedback.x() + feedforward.x(), feedback.y() + feedforward.y(),
                                    feedback.z() + feedforward.z());
    *saturated = mixer_saturated ||
                 (unbounded - Eigen::Vector3d(accel_xy.x(), accel_xy.y(), accel_z)).norm() > 1e-9;
  }
  const double kf = model_.thrust_coefficient_n_per_rpm2;
  Eigen::Vector4d rpm;
  for (int i = 0; i < 4; ++i) rpm(i) = std::sqrt(rotor_force(i) / kf);
  return rpm;
}

}  // namespace swan::simulate
