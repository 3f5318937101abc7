#include "core/export/trajectory_fit.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <string>

namespace swan::export_ {
namespace {

constexpr int kDegree = 7;
// Least-squares samples per segment for the two free control points.
constexpr int kLeastSquaresSamples = 24;
// Error-check samples per segment at least (short segments), whatever check_step_s says.
constexpr int kMinCheckSamples = 8;

double Binomial(int n, int k) {
  double r = 1.0;
  for (int i = 1; i <= k; ++i) r = r * (n - k + i) / i;
  return r;
}

std::array<double, 8> Bernstein(double s) {
  std::array<double, 8> b{};
  const double u = 1.0 - s;
  for (int i = 0; i <= kDegree; ++i) {
    b[static_cast<std::size_t>(i)] =
        Binomial(kDegree, i) * std::pow(s, i) * std::pow(u, kDegree - i);
  }
  return b;
}

struct State {
  Eigen::Vector3d p, v, a;
};

State StateAt(const PiecewisePolynomial& path, double t) {
  return {path.Evaluate(t, 0), path.Evaluate(t, 1), path.Evaluate(t, 2)};
}

// The segment over [ta, ta + T] matching `s0` and `s1` (eq. for the Bezier end derivatives:
// B'(0) = n (P1 - P0) / T, B''(0) = n (n - 1) (P2 - 2 P1 + P0) / T^2, symmetric at s = 1).
BezierSegment BuildSegment(const PiecewisePolynomial& path, double ta, int duration_ms,
                           const State& s0, const State& s1) {
  BezierSegment seg;
  seg.duration_ms = duration_ms;
  const double T = duration_ms / 1000.0;
  auto& P = seg.control;
  P[0] = s0.p;
  P[1] = s0.p + s0.v * T / kDegree;
  P[2] = 2.0 * P[1] - P[0] + s0.a * T * T / (kDegree * (kDegree - 1));
  P[7] = s1.p;
  P[6] = s1.p - s1.v * T / kDegree;
  P[5] = 2.0 * P[6] - P[7] + s1.a * T * T / (kDegree * (kDegree - 1));
  double m33 = 0.0, m34 = 0.0, m44 = 0.0;
  Eigen::Vector3d r3 = Eigen::Vector3d::Zero();
  Eigen::Vector3d r4 = Eigen::Vector3d::Zero();
  for (int m = 0; m < kLeastSquaresSamples; ++m) {
    const double s = (m + 0.5) / kLeastSquaresSamples;
    const auto b = Bernstein(s);
    Eigen::Vector3d r = path.Evaluate(ta + s * T);
    for (std::size_t i : {0u, 1u, 2u, 5u, 6u, 7u}) r -= b[i] * P[i];
    m33 += b[3] * b[3];
    m34 += b[3] * b[4];
    m44 += b[4] * b[4];
    r3 += b[3] * r;
    r4 += b[4] * r;
  }
  const double det = m33 * m44 - m34 * m34;
  if (std::abs(det) > 1e-300) {
    P[3] = (m44 * r3 - m34 * r4) / det;
    P[4] = (m33 * r4 - m34 * r3) / det;
  } else {
    P[3] = P[2];
    P[4] = P[5];
  }
  return seg;
}

struct SegmentError {
  double value = 0.0;
  double time_s = 0.0;
};

// The largest distance to the path at the check samples; infinite where the segment dips more
// than kFloorSlackM below `floor_z_m` (a landing that overshoots into the ground is not a fit).
constexpr double kFloorSlackM = 0.001;
SegmentError MaxError(const PiecewisePolynomial& path, double ta, const BezierSegment& seg,
                      double check_step_s, double floor_z_m) {
  const double T = seg.duration_ms / 1000.0;
  const int samples = std::max(kMinCheckSamples, static_cast<int>(std::ceil(T / check_step_s)));
  std::array<std::array<double, 8>, 3> power;
  for (std::size_t axis = 0; axis < 3; ++axis) {
    std::array<double, 8> c;
    for (std::size_t i = 0; i < 8; ++i) c[i] = seg.control[i][static_cast<Eigen::Index>(axis)];
    power[axis] = BezierToPower(c, T);
  }
  SegmentError worst;
  for (int k = 1; k < samples; ++k) {
    const double tau = T * k / samples;
    Eigen::Vector3d q;
    for (std::size_t axis = 0; axis < 3; ++axis) {
      double x = power[axis][7];
      for (int i = 6; i >= 0; --i) x = x * tau + power[axis][static_cast<std::size_t>(i)];
      q[static_cast<Eigen::Index>(axis)] = x;
    }
    const double e = q.z() < floor_z_m - kFloorSlackM
                         ? std::numeric_limits<double>::infinity()
                         : (q - path.Evaluate(ta + tau)).norm();
    if (e > worst.value) worst = SegmentError{e, ta + tau};
  }
  return worst;
}

}  // namespace

std::array<double, 8> BezierToPower(const std::array<double, 8>& control, double duration_s) {
  std::array<double, 8> c{};
  double t_power = 1.0;
  for (int j = 0; j <= kDegree; ++j) {
    double sum = 0.0;
    for (int i = 0; i <= j; ++i) {
      const double sign = ((j - i) % 2 == 0) ? 1.0 : -1.0;
      sum += sign * Binomial(j, i) * control[static_cast<std::size_t>(i)];
    }
    c[static_cast<std::size_t>(j)] = Binomial(kDegree, j) * sum / t_power;
    t_power *= duration_s;
  }
  return c;
}

Eigen::Vector3d EvaluateBezier(const std::array<Eigen::Vector3d, 8>& control, double s) {
  std::array<Eigen::Vector3d, 8> q = control;
  for (int level = kDegree; level > 0; --level) {
    for (int i = 0; i < level; ++i) {
      q[static_cast<std::size_t>(i)] =
          (1.0 - s) * q[static_cast<std::size_t>(i)] + s * q[static_cast<std::size_t>(i + 1)];
    }
  }
  return q[0];
}

Expected<FittedPath> FitSepticBezier(const PiecewisePolynomial& path, double begin_s, double end_s,
                                     const FitOptions& options) {
  if (path.Empty()) return MakeError(ErrorCode::kInvalidArgument, "fit: the path is empty");
  if (!(end_s >= begin_s)) {
    return MakeError(ErrorCode::kInvalidArgument, "fit: the window ends before it begins");
  }
  FittedPath fit;
  fit.begin_s = begin_s;
  fit.start_m = path.Evaluate(begin_s);
  const long total_ms = std::lround((end_s - begin_s) * 1000.0);
  const int step = std::max(1, options.knot_step_ms);
  const int max_len = std::max(step, options.max_segment_ms);
  long at_ms = 0;
  State start = StateAt(path, begin_s);
  while (at_ms < total_ms) {
    const double ta = begin_s + at_ms / 1000.0;
    const long remaining = total_ms - at_ms;
    const long cap = std::min<long>(remaining, max_len);
    // Candidate lengths in knot steps; the last candidate is `cap` itself.
    const long max_steps = (cap + step - 1) / step;
    const auto length_of = [&](long steps) {
      return static_cast<int>(std::min<long>(steps * step, cap));
    };
    const auto attempt = [&](long steps, BezierSegment* out, SegmentError* err, State* end) {
      const int len = length_of(steps);
      const State s1 = StateAt(path, ta + len / 1000.0);
      BezierSegment seg = BuildSegment(path, ta, len, start, s1);
      const SegmentError e = MaxError(path, ta, seg, options.check_step_s, options.floor_z_m);
      if (e.value > options.tolerance_m) return false;
      *out = seg;
      *err = e;
      *end = s1;
      return true;
    };
    BezierSegment best;
    SegmentError best_err;
    State best_end;
    long good = 0;
    long bad = 0;
    // Grow from the shortest allowed length; if even that does not fit, from one knot step.
    const long min_steps =
        std::clamp<long>((std::min<long>(options.min_segment_ms, cap) + step - 1) / step, 1,
                         max_steps);
    if (min_steps > 1 && attempt(min_steps, &best, &best_err, &best_end)) {
      good = min_steps;
    }
    for (long steps = good > 0 ? good * 2 : 1; good < max_steps; steps *= 2) {
      const long s = std::min(steps, max_steps);
      if (attempt(s, &best, &best_err, &best_end)) {
        good = s;
        if (s == max_steps) break;
      } else {
        bad = s;
        break;
      }
    }
    if (good == 0) {
      return MakeError(ErrorCode::kInfeasible, "fit: the path cannot be followed within " +
                                                   std::to_string(options.tolerance_m) +
                                                   " m even by a " + std::to_string(length_of(1)) +
                                                   " ms segment at t = " + std::to_string(ta) +
                                                   " s (is the path discontinuous there?)");
    }
    while (bad > good + 1) {
      const long mid = (good + bad) / 2;
      BezierSegment seg;
      SegmentError err;
      State end;
      if (attempt(mid, &seg, &err, &end)) {
        good = mid;
        best = seg;
        best_err = err;
        best_end = end;
      } else {
        bad = mid;
      }
    }
    // A remainder shorter than min_segment_ms: end this segment earlier so that the next one
    // can be long enough (a shorter segment fits whenever a longer one does, nearly always).
    const long rest = remaining - best.duration_ms;
    if (rest > 0 && rest < options.min_segment_ms && good > min_steps) {
      const long shorter = (remaining - options.min_segment_ms) / step;
      if (shorter >= min_steps && shorter < good) {
        BezierSegment seg;
        SegmentError err;
        State end;
        if (attempt(shorter, &seg, &err, &end)) {
          best = seg;
          best_err = err;
          best_end = end;
        }
      }
    }
    if (best_err.value > fit.max_error_m) {
      fit.max_error_m = best_err.value;
      fit.max_error_time_s = best_err.time_s;
    }
    at_ms += best.duration_ms;
    start = best_end;
    fit.segments.push_back(best);
  }
  return fit;
}

}  // namespace swan::export_
