#include "core/plan/quintic.h"

#include <algorithm>
#include <cassert>
#include <cmath>

namespace swan::plan {

Eigen::Vector3d Quintic::Evaluate(double tau, int derivative) const {
  Eigen::Vector3d out = Eigen::Vector3d::Zero();
  for (int k = 5; k >= derivative; --k) {
    double factor = 1.0;
    for (int j = 0; j < derivative; ++j) factor *= static_cast<double>(k - j);
    out = out * tau + factor * c[static_cast<std::size_t>(k)];
  }
  return out;
}

Quintic Quintic::Shifted(double tau0, double duration) const {
  Quintic q;
  q.duration_s = duration;
  // Taylor expansion about tau0: c'_k = p^(k)(tau0) / k!.
  double factorial = 1.0;
  for (int k = 0; k <= 5; ++k) {
    if (k > 0) factorial *= static_cast<double>(k);
    q.c[static_cast<std::size_t>(k)] = Evaluate(tau0, k) / factorial;
  }
  return q;
}

Quintic QuinticHermite(const State3& from, const State3& to, double duration_s) {
  assert(duration_s > 0.0);
  const double t = duration_s;
  const double t2 = t * t;
  const double t3 = t2 * t;
  const double t4 = t3 * t;
  const double t5 = t4 * t;
  Quintic q;
  q.duration_s = t;
  q.c[0] = from.p;
  q.c[1] = from.v;
  q.c[2] = 0.5 * from.a;
  // The standard closed form for c3..c5 (solving the 3x3 end conditions).
  const Eigen::Vector3d dp = to.p - from.p;
  q.c[3] = (20.0 * dp - (8.0 * to.v + 12.0 * from.v) * t - (3.0 * from.a - to.a) * t2) / (2.0 * t3);
  q.c[4] = (-30.0 * dp + (14.0 * to.v + 16.0 * from.v) * t + (3.0 * from.a - 2.0 * to.a) * t2) /
           (2.0 * t4);
  q.c[5] = (12.0 * dp - 6.0 * (to.v + from.v) * t + (to.a - from.a) * t2) / (2.0 * t5);
  return q;
}

Peaks SamplePeaks(const Quintic& q, int samples) {
  Peaks peaks;
  for (int i = 0; i <= samples; ++i) {
    const double tau = q.duration_s * static_cast<double>(i) / samples;
    const Eigen::Vector3d v = q.Evaluate(tau, 1);
    peaks.speed = std::max(peaks.speed, v.norm());
    peaks.vertical_speed = std::max(peaks.vertical_speed, std::abs(v.z()));
    peaks.accel = std::max(peaks.accel, q.Evaluate(tau, 2).norm());
  }
  return peaks;
}

bool WithinLimits(const Peaks& peaks, const Limits& limits) {
  return peaks.speed <= limits.speed_mps && peaks.accel <= limits.accel_mps2 &&
         peaks.vertical_speed <= limits.vertical_speed_mps;
}

double RestToRestDuration(double distance_m, double speed_mps, double accel_mps2) {
  const double d = std::abs(distance_m);
  return std::max(1.875 * d / speed_mps, std::sqrt(5.7735 * d / accel_mps2));
}

double MinimumQuinticDuration(const State3& from, const State3& to, const Limits& limits) {
  auto ok = [&](double t) {
    return WithinLimits(SamplePeaks(QuinticHermite(from, to, t)), limits);
  };
  const double dist = (to.p - from.p).norm();
  // A floor that keeps the bisection away from T = 0 for coincident states.
  double lo = std::max(1e-2, dist / limits.speed_mps);
  double hi = std::max(lo, RestToRestDuration(dist, limits.speed_mps, limits.accel_mps2));
  int guard = 0;
  while (!ok(hi) && guard++ < 40) {
    lo = hi;
    hi *= 1.5;
  }
  if (ok(lo)) return lo;
  for (int iter = 0; iter < 12; ++iter) {
    const double mid = 0.5 * (lo + hi);
    if (ok(mid)) {
      hi = mid;
    } else {
      lo = mid;
    }
  }
  return hi;
}

namespace {

// A state at rest at `p`.
State3 RestAt(const Eigen::Vector3d& p) {
  State3 s;
  s.p = p;
  return s;
}

// The quintic from `s` to rest, ending where the drone naturally stops (s.p + v T / 2 + a T^2 /
// 12), over the shortest duration (>= 0.5 s) within `limits`. Its time reversal, with the
// velocity negated, accelerates from rest into `s`.
Quintic BrakeToRest(const State3& s, const Limits& limits) {
  auto brake = [&](double t) {
    return QuinticHermite(s, RestAt(s.p + s.v * (0.5 * t) + s.a * (t * t / 12.0)), t);
  };
  auto ok = [&](double t) { return WithinLimits(SamplePeaks(brake(t)), limits); };
  double lo = 0.5;
  if (ok(lo)) return brake(lo);
  double hi = lo;
  int guard = 0;
  while (!ok(hi) && guard++ < 40) {
    lo = hi;
    hi *= 2.0;
  }
  for (int iter = 0; iter < 10; ++iter) {
    const double mid = 0.5 * (lo + hi);
    (ok(mid) ? hi : lo) = mid;
  }
  return brake(hi);
}

// The largest distance of the pieces (sampled) from the segment a -> b.
double MaxDistanceFromChord(const std::vector<Quintic>& pieces, const Eigen::Vector3d& a,
                            const Eigen::Vector3d& b) {
  const Eigen::Vector3d ab = b - a;
  const double len2 = ab.squaredNorm();
  double worst = 0.0;
  for (const Quintic& q : pieces) {
    constexpr int kSamples = 48;
    for (int i = 0; i <= kSamples; ++i) {
      const Eigen::Vector3d p = q.Evaluate(q.duration_s * i / kSamples);
      const double u = len2 > 0.0 ? std::clamp((p - a).dot(ab) / len2, 0.0, 1.0) : 0.0;
      worst = std::max(worst, (p - (a + u * ab)).norm());
    }
  }
  return worst;
}

}  // namespace

std::vector<Quintic> TransitionQuintics(const State3& from, const State3& to, double duration_s,
                                        const Limits& limits) {
  std::vector<Quintic> single = {QuinticHermite(from, to, duration_s)};
  const Limits gentle{0.5 * limits.speed_mps, 0.5 * limits.vertical_speed_mps,
                      0.5 * limits.accel_mps2};
  const Quintic brake = BrakeToRest(from, gentle);
  State3 reversed = to;
  reversed.v = -to.v;
  const Quintic reversed_brake = BrakeToRest(reversed, gentle);
  const Eigen::Vector3d stop = brake.Evaluate(brake.duration_s);
  const Eigen::Vector3d start = reversed_brake.Evaluate(reversed_brake.duration_s);
  const double glide = duration_s - brake.duration_s - reversed_brake.duration_s;
  const double glide_needed =
      RestToRestDuration((start - stop).norm(),
                         std::min(gentle.speed_mps, gentle.vertical_speed_mps), gentle.accel_mps2);
  if (glide <= 0.0 || glide < glide_needed) return single;
  std::vector<Quintic> split = {brake, QuinticHermite(RestAt(stop), RestAt(start), glide),
                                QuinticHermite(RestAt(start), to, reversed_brake.duration_s)};
  return MaxDistanceFromChord(split, from.p, to.p) < MaxDistanceFromChord(single, from.p, to.p)
             ? split
             : single;
}

}  // namespace swan::plan
