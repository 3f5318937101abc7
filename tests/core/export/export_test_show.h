// A small deterministic SafeShow for the export tests, independent of the renderer's synthetic
// show: drones on a pad grid 1 m apart take off, sway on small loops, land. Paths are C^1 cubic
// Hermite pieces at 8 Hz (like the MPC filter's output), LEDs change every video frame.
#pragma once

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <numbers>
#include <vector>

#include "core/model/safe_show.h"

namespace swan::export_::testing {

struct TestShowOptions {
  int drones = 4;
  double duration_s = 24.0;
  double sway_radius_m = 0.3;
  double sway_period_s = 6.0;
  double piece_s = 0.125;
  std::string preset = "crazyflie-sim";
  // Where the pad grid starts (the float32 noise of the formats grows with distance from it).
  Eigen::Vector3d pad_origin_m = Eigen::Vector3d::Zero();
  // Drones whose colours jump every video frame (pseudo-random levels): light programmes of
  // 5 bytes a frame, longer than the Crazyflie's light memory in a show of a minute or more.
  std::vector<int> flickering_drones = {};
};

inline double SmoothStep(double u) {
  u = std::clamp(u, 0.0, 1.0);
  return u * u * u * (10.0 + u * (-15.0 + 6.0 * u));
}

// Timeline as fractions of the duration: ground, takeoff, active, landing, ground.
inline Eigen::Vector3d TestPosition(const TestShowOptions& o, int k, const Eigen::Vector3d& pad,
                                    double t) {
  const double d = o.duration_s;
  const double up =
      SmoothStep((t - 0.08 * d) / (0.17 * d)) * SmoothStep((0.92 * d - t) / (0.17 * d));
  const double tau = t - 0.25 * d;
  const double active = 0.5 * d;
  const double ramp = SmoothStep(tau / 2.0) * SmoothStep((active - tau) / 2.0);
  const double w = 2.0 * std::numbers::pi / o.sway_period_s;
  // Small phase steps keep neighbours (1 m apart) far outside the Crazyflie envelope.
  const double phase = 0.15 * k;
  const double sway = (tau > 0.0 && tau < active) ? o.sway_radius_m * ramp : 0.0;
  return pad + Eigen::Vector3d(sway * std::sin(w * tau + phase) - sway * std::sin(phase),
                               sway * std::cos(w * tau + phase) - sway * std::cos(phase), 1.5 * up);
}

inline SafeShow MakeTestSafeShow(const TestShowOptions& o = {}) {
  SafeShow safe;
  safe.control_rate_hz = 8.0;
  Show& show = safe.show;
  show.duration_s = o.duration_s;
  show.vehicle_preset = o.preset;
  const int side = static_cast<int>(std::ceil(std::sqrt(o.drones)));
  const int pieces = static_cast<int>(std::lround(o.duration_s / o.piece_s));
  const double d = o.duration_s;
  for (int k = 0; k < o.drones; ++k) {
    DroneTrack drone;
    drone.pad_m = o.pad_origin_m + Eigen::Vector3d(k % side, k / side, 0.0);
    std::vector<double> breaks;
    std::vector<double> coeffs;
    constexpr double kH = 1e-5;
    const auto pos = [&](double t) -> Eigen::Vector3d {
      return TestPosition(o, k, drone.pad_m, t);
    };
    const auto vel = [&](double t) -> Eigen::Vector3d {
      return (pos(t + kH) - pos(t - kH)) / (2.0 * kH);
    };
    for (int i = 0; i <= pieces; ++i) breaks.push_back(i * o.duration_s / pieces);
    for (int i = 0; i < pieces; ++i) {
      const double t0 = breaks[static_cast<std::size_t>(i)];
      const double t1 = breaks[static_cast<std::size_t>(i) + 1];
      const double h = t1 - t0;
      const Eigen::Vector3d p0 = pos(t0), p1 = pos(t1), v0 = vel(t0), v1 = vel(t1);
      for (int a = 0; a < 3; ++a) {
        coeffs.push_back(p0[a]);
        coeffs.push_back(v0[a]);
        coeffs.push_back((3.0 * (p1[a] - p0[a]) / h - 2.0 * v0[a] - v1[a]) / h);
        coeffs.push_back((2.0 * (p0[a] - p1[a]) / h + v0[a] + v1[a]) / (h * h));
      }
    }
    drone.path = PiecewisePolynomial(3, std::move(breaks), std::move(coeffs));
    drone.phases = {{0.08 * d, 0.25 * d, FlightPhase::kTakeoff},
                    {0.25 * d, 0.75 * d, FlightPhase::kActive},
                    {0.75 * d, 0.92 * d, FlightPhase::kLanding}};
    // Colours per 30 fps video frame while active, soft white on takeoff and landing.
    drone.leds.keyframes.push_back({0.08 * d, {40, 40, 40}});
    const bool flickers = std::find(o.flickering_drones.begin(), o.flickering_drones.end(), k) !=
                          o.flickering_drones.end();
    std::uint32_t noise = 12345u + static_cast<std::uint32_t>(k);
    for (double t = 0.25 * d; t < 0.75 * d; t += 1.0 / 30.0) {
      const double u = (t - 0.25 * d) / (0.5 * d);
      if (flickers) {
        noise = noise * 1664525u + 1013904223u;  // a fixed LCG: the same show on every library
        drone.leds.keyframes.push_back(
            {t,
             {static_cast<std::uint8_t>(noise >> 24), static_cast<std::uint8_t>(noise >> 16),
              static_cast<std::uint8_t>(noise >> 8)}});
        continue;
      }
      drone.leds.keyframes.push_back(
          {t,
           {static_cast<std::uint8_t>(127.5 + 127.5 * std::sin(6.0 * u + k)),
            static_cast<std::uint8_t>(127.5 + 127.5 * std::sin(6.0 * u + k + 2.0)),
            static_cast<std::uint8_t>(k % 3 == 0 && u > 0.5 ? 0 : 200)}});
    }
    drone.leds.keyframes.push_back({0.75 * d, {40, 40, 40}});
    drone.leds.keyframes.push_back({0.92 * d, {40, 40, 40}});
    drone.leds.keyframes.push_back({0.92 * d, {0, 0, 0}});
    show.drones.push_back(std::move(drone));
  }
  return safe;
}

}  // namespace swan::export_::testing
