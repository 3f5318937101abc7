// Quintic boundary-value pieces: the C^2 building block of transitions, takeoffs and landings
// (the paper's "Trajectory Assembly": each transition is a boundary-value problem matching
// position, velocity and acceleration at both ends).
#pragma once

#include <Eigen/Core>
#include <array>
#include <vector>

namespace swan::plan {

// Position, velocity, acceleration of a point (metres, m/s, m/s^2).
struct State3 {
  Eigen::Vector3d p = Eigen::Vector3d::Zero();
  Eigen::Vector3d v = Eigen::Vector3d::Zero();
  Eigen::Vector3d a = Eigen::Vector3d::Zero();
};

// A degree-5 polynomial in local time tau in [0, duration]: p(tau) = sum_k c[k] tau^k.
struct Quintic {
  double duration_s = 0.0;
  std::array<Eigen::Vector3d, 6> c{};

  [[nodiscard]] Eigen::Vector3d Evaluate(double tau, int derivative = 0) const;
  // The same polynomial re-expanded about tau0: q(u) = p(tau0 + u), over `duration`.
  [[nodiscard]] Quintic Shifted(double tau0, double duration) const;
};

// The unique quintic over `duration_s` (> 0) from `from` to `to` (Hermite interpolation of p, v,
// a).
Quintic QuinticHermite(const State3& from, const State3& to, double duration_s);

// Peak ||v|| and ||a|| of q, sampled at `samples` + 1 evenly spaced times including both ends.
struct Peaks {
  double speed = 0.0;
  double accel = 0.0;
  double vertical_speed = 0.0;  // |v_z|
};
Peaks SamplePeaks(const Quintic& q, int samples = 32);

// Kinematic limits for one manoeuvre.
struct Limits {
  double speed_mps = 0.0;
  double vertical_speed_mps = 0.0;
  double accel_mps2 = 0.0;
};

[[nodiscard]] bool WithinLimits(const Peaks& peaks, const Limits& limits);

// The shortest duration (to a relative resolution of ~0.2 %) for which the quintic from `from`
// to `to` stays within `limits` when sampled: doubling from a lower bound, then bisection. The
// reference's estimate_transition_time_quintic, the t_req of eq. 9.
double MinimumQuinticDuration(const State3& from, const State3& to, const Limits& limits);

// The transition from `from` (the end of one segment) to `to` (the start of the next) over
// `duration_s`, as consecutive quintics whose durations sum to it, C^2 throughout: either the
// single quintic of eq. 9 or, where the gap is long, brake to rest, glide rest-to-rest and
// accelerate into the next segment (both manoeuvres within half of `limits`). The single quintic
// keeps the end velocities for a time that grows with the gap, so on a long gap it swings far off
// the line between the ends (measured: 5 m below the floor on a 2000-drone whale show); of the
// two, the one whose largest distance from the chord from.p -> to.p is smaller is returned.
std::vector<Quintic> TransitionQuintics(const State3& from, const State3& to, double duration_s,
                                        const Limits& limits);

// The rest-to-rest quintic 10 s^3 - 15 s^4 + 6 s^5 over distance d peaks at v = 1.875 d / T and
// a = 5.7735 d / T^2 (s = tau / T); the shortest T meeting both limits.
double RestToRestDuration(double distance_m, double speed_mps, double accel_mps2);

}  // namespace swan::plan
