// Small hand-built shows for the simulate and report tests: quintic Hermite paths through an
// analytic motion, so position, velocity and acceleration are continuous and exact at the knots.
#pragma once

#include <Eigen/Core>
#include <algorithm>
#include <cmath>
#include <functional>
#include <vector>

#include "core/model/safe_show.h"

namespace swan::testing {

struct MotionSample {
  Eigen::Vector3d p = Eigen::Vector3d::Zero();
  Eigen::Vector3d v = Eigen::Vector3d::Zero();
  Eigen::Vector3d a = Eigen::Vector3d::Zero();
};

// A degree-5 PiecewisePolynomial matching `motion` (position, velocity, acceleration) at knots
// every `piece_s` over [0, duration_s].
inline PiecewisePolynomial QuinticPath(const std::function<MotionSample(double)>& motion,
                                       double duration_s, double piece_s) {
  const int pieces = static_cast<int>(std::ceil(duration_s / piece_s - 1e-9));
  std::vector<double> breaks;
  std::vector<double> coefficients;
  for (int i = 0; i <= pieces; ++i) breaks.push_back(std::min(i * piece_s, duration_s));
  for (int i = 0; i < pieces; ++i) {
    const double h = breaks[static_cast<std::size_t>(i) + 1] - breaks[static_cast<std::size_t>(i)];
    const MotionSample s0 = motion(breaks[static_cast<std::size_t>(i)]);
    const MotionSample s1 = motion(breaks[static_cast<std::size_t>(i) + 1]);
    for (int a = 0; a < 3; ++a) {
      const double p0 = s0.p[a], v0 = s0.v[a], a0 = s0.a[a];
      const double p1 = s1.p[a], v1 = s1.v[a], a1 = s1.a[a];
      coefficients.push_back(p0);
      coefficients.push_back(v0);
      coefficients.push_back(a0 / 2.0);
      coefficients.push_back(
          (20.0 * (p1 - p0) - (8.0 * v1 + 12.0 * v0) * h - (3.0 * a0 - a1) * h * h) /
          (2.0 * h * h * h));
      coefficients.push_back(
          (30.0 * (p0 - p1) + (14.0 * v1 + 16.0 * v0) * h + (3.0 * a0 - 2.0 * a1) * h * h) /
          (2.0 * h * h * h * h));
      coefficients.push_back((12.0 * (p1 - p0) - 6.0 * (v1 + v0) * h - (a0 - a1) * h * h) /
                             (2.0 * h * h * h * h * h));
    }
  }
  return PiecewisePolynomial(5, std::move(breaks), std::move(coefficients));
}

// Rises from `pad` to `pad` + (0, 0, height) over rise_s with a quintic smoothstep.
inline MotionSample Rise(const Eigen::Vector3d& pad, double height, double rise_s, double t) {
  const double u = std::clamp(t / rise_s, 0.0, 1.0);
  const double s = u * u * u * (10.0 - 15.0 * u + 6.0 * u * u);
  const double ds = (t < 0.0 || t > rise_s) ? 0.0 : 30.0 * u * u * (1.0 - u) * (1.0 - u) / rise_s;
  const double dds =
      (t < 0.0 || t > rise_s) ? 0.0 : 60.0 * u * (1.0 - u) * (1.0 - 2.0 * u) / (rise_s * rise_s);
  return {pad + Eigen::Vector3d(0.0, 0.0, height * s), Eigen::Vector3d(0.0, 0.0, height * ds),
          Eigen::Vector3d(0.0, 0.0, height * dds)};
}

// One drone: takes off from `pad` to 1 m above it over [0, 3 s), then circles (radius_m, centre
// above the pad shifted by -radius in x so that the circle starts where the rise ends) with an
// angular speed ramping to speed_mps / radius over 2 s. Phases: takeoff [0, 3), active [3, end).
inline DroneTrack CircleDrone(const Eigen::Vector3d& pad, double radius_m, double speed_mps,
                              double duration_s) {
  constexpr double kRiseS = 3.0;
  constexpr double kRampS = 2.0;
  const double omega = speed_mps / radius_m;
  const Eigen::Vector3d top = pad + Eigen::Vector3d(0.0, 0.0, 1.0);
  const Eigen::Vector3d centre = top - Eigen::Vector3d(radius_m, 0.0, 0.0);
  auto motion = [=](double t) {
    if (t < kRiseS) return Rise(pad, 1.0, kRiseS, t);
    const double tau = t - kRiseS;
    const double theta =
        tau < kRampS ? omega * tau * tau / (2.0 * kRampS) : omega * (tau - kRampS / 2.0);
    const double dtheta = tau < kRampS ? omega * tau / kRampS : omega;
    const double ddtheta = tau < kRampS ? omega / kRampS : 0.0;
    const Eigen::Vector3d radial(std::cos(theta), std::sin(theta), 0.0);
    const Eigen::Vector3d tangent(-std::sin(theta), std::cos(theta), 0.0);
    return MotionSample{centre + radius_m * radial, radius_m * dtheta * tangent,
                        radius_m * ddtheta * tangent - radius_m * dtheta * dtheta * radial};
  };
  DroneTrack drone;
  drone.path = QuinticPath(motion, duration_s, 0.1);
  drone.pad_m = pad;
  drone.phases = {{0.0, kRiseS, FlightPhase::kTakeoff}, {kRiseS, duration_s, FlightPhase::kActive}};
  return drone;
}

inline SafeShow ShowOf(std::vector<DroneTrack> drones, double duration_s) {
  SafeShow safe;
  safe.show.drones = std::move(drones);
  safe.show.duration_s = duration_s;
  safe.show.vehicle_preset = "crazyflie-sim";
  safe.show.plane = ShowPlane::kHorizontal;
  safe.control_rate_hz = 8.0;
  return safe;
}

}  // namespace swan::testing
