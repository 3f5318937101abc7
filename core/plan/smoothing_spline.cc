#include "core/plan/smoothing_spline.h"

#include <algorithm>
#include <cassert>
#include <cmath>
#include <limits>

namespace swan::plan {
namespace {

// With unit knot spacing h = 1 the Reinsch matrices are constant along their bands:
// Q^T has rows [1, -2, 1]; R = tridiag(1/6, 2/3, 1/6); Q^T Q = pentadiag(1, -4, 6, -4, 1).
constexpr double kRDiag = 2.0 / 3.0;
constexpr double kROff = 1.0 / 6.0;

struct ReinschSolve {
  std::vector<Eigen::Vector2d> gamma;   // interior second derivatives, m = n - 2
  std::vector<Eigen::Vector2d> fitted;  // n fitted values
  double rss = 0.0;
  double trace_residual = 0.0;  // tr(I - A)
};

// Factors B = R + lambda Q^T Q = L D L^T (L unit lower, bandwidth 2) and solves for gamma; with
// `want_trace` also the band of B^{-1} for tr(I - A) = lambda tr(B^{-1} Q^T Q).
ReinschSolve Solve(const std::vector<Eigen::Vector2d>& y, double lambda, bool want_trace) {
  const int n = static_cast<int>(y.size());
  const int m = n - 2;
  assert(m >= 1);
  const double b0 = kRDiag + 6.0 * lambda;
  const double b1 = kROff - 4.0 * lambda;
  const double b2 = lambda;
  std::vector<double> d(static_cast<std::size_t>(m)), l1(static_cast<std::size_t>(m), 0.0),
      l2(static_cast<std::size_t>(m), 0.0);
  auto at = [](std::vector<double>& v, int i) -> double& { return v[static_cast<std::size_t>(i)]; };
  for (int j = 0; j < m; ++j) {
    if (j >= 2) at(l2, j) = b2 / at(d, j - 2);
    if (j >= 1) {
      const double correction = j >= 2 ? at(l2, j) * at(l1, j - 1) * at(d, j - 2) : 0.0;
      at(l1, j) = (b1 - correction) / at(d, j - 1);
    }
    double dj = b0;
    if (j >= 1) dj -= at(l1, j) * at(l1, j) * at(d, j - 1);
    if (j >= 2) dj -= at(l2, j) * at(l2, j) * at(d, j - 2);
    at(d, j) = dj;
  }

  ReinschSolve out;
  std::vector<Eigen::Vector2d>& g = out.gamma;
  g.assign(static_cast<std::size_t>(m), Eigen::Vector2d::Zero());
  auto yi = [&](int i) -> const Eigen::Vector2d& { return y[static_cast<std::size_t>(i)]; };
  auto gi = [&](int i) -> Eigen::Vector2d& { return g[static_cast<std::size_t>(i)]; };
  for (int j = 0; j < m; ++j) {
    Eigen::Vector2d z = yi(j) - 2.0 * yi(j + 1) + yi(j + 2);  // (Q^T y)_j
    if (j >= 1) z -= at(l1, j) * gi(j - 1);
    if (j >= 2) z -= at(l2, j) * gi(j - 2);
    gi(j) = z;
  }
  for (int j = 0; j < m; ++j) gi(j) /= at(d, j);
  for (int j = m - 1; j >= 0; --j) {
    if (j + 1 < m) gi(j) -= at(l1, j + 1) * gi(j + 1);
    if (j + 2 < m) gi(j) -= at(l2, j + 2) * gi(j + 2);
  }

  // Residual y - f = lambda Q gamma; (Q gamma)_i = gamma_{i-2} - 2 gamma_{i-1} + gamma_i (knot i,
  // interior indices shifted by one, out-of-range terms zero).
  out.fitted.resize(static_cast<std::size_t>(n));
  for (int i = 0; i < n; ++i) {
    Eigen::Vector2d qg = Eigen::Vector2d::Zero();
    if (i - 2 >= 0 && i - 2 < m) qg += gi(i - 2);
    if (i - 1 >= 0 && i - 1 < m) qg -= 2.0 * gi(i - 1);
    if (i < m) qg += gi(i);
    const Eigen::Vector2d r = lambda * qg;
    out.fitted[static_cast<std::size_t>(i)] = yi(i) - r;
    out.rss += r.squaredNorm();
  }

  if (want_trace) {
    // Takahashi's recursion for the band of Sigma = B^{-1}: Sigma = D^{-1} L^{-1} + (I - L^T)
    // Sigma, run from the last row up; only entries within the band are needed.
    std::vector<double> s0(static_cast<std::size_t>(m)), s1(static_cast<std::size_t>(m), 0.0),
        s2(static_cast<std::size_t>(m), 0.0);
    for (int i = m - 1; i >= 0; --i) {
      const double la = i + 1 < m ? at(l1, i + 1) : 0.0;
      const double lb = i + 2 < m ? at(l2, i + 2) : 0.0;
      const double s11 = i + 1 < m ? at(s0, i + 1) : 0.0;
      const double s12 = i + 1 < m ? at(s1, i + 1) : 0.0;  // Sigma_{i+1,i+2}
      const double s22 = i + 2 < m ? at(s0, i + 2) : 0.0;
      const double sigma_i2 = -la * s12 - lb * s22;
      const double sigma_i1 = -la * s11 - lb * s12;
      at(s2, i) = sigma_i2;
      at(s1, i) = sigma_i1;
      at(s0, i) = 1.0 / at(d, i) - la * sigma_i1 - lb * sigma_i2;
    }
    double trace = 0.0;
    for (int i = 0; i < m; ++i) {
      trace += 6.0 * at(s0, i);
      if (i + 1 < m) trace += 2.0 * -4.0 * at(s1, i);
      if (i + 2 < m) trace += 2.0 * at(s2, i);
    }
    out.trace_residual = lambda * trace;
  }
  return out;
}

double Gcv(const std::vector<Eigen::Vector2d>& y, double lambda) {
  const ReinschSolve s = Solve(y, lambda, true);
  const double n = static_cast<double>(y.size());
  if (!(s.trace_residual > 0.0)) return std::numeric_limits<double>::infinity();
  return n * s.rss / (s.trace_residual * s.trace_residual);
}

}  // namespace

double SmoothingSpline::GcvScore(const std::vector<Eigen::Vector2d>& points, double lambda) {
  assert(points.size() >= 3);
  return Gcv(points, lambda);
}

SmoothingSpline SmoothingSpline::Fit(double start_time,
                                     const std::vector<Eigen::Vector2d>& points) {
  assert(points.size() >= 3);
  // A coarse scan of log10(lambda) in [-6, 6], then golden-section refinement around the best
  // grid point. Deterministic: ties keep the smallest lambda.
  constexpr int kGrid = 49;
  constexpr double kLogMin = -6.0;
  constexpr double kLogMax = 6.0;
  const double step = (kLogMax - kLogMin) / (kGrid - 1);
  int best = 0;
  double best_score = std::numeric_limits<double>::infinity();
  for (int k = 0; k < kGrid; ++k) {
    const double score = Gcv(points, std::pow(10.0, kLogMin + step * k));
    if (score < best_score) {
      best_score = score;
      best = k;
    }
  }
  double lo = kLogMin + step * std::max(0, best - 1);
  double hi = kLogMin + step * std::min(kGrid - 1, best + 1);
  const double phi = (std::sqrt(5.0) - 1.0) / 2.0;
  double x1 = hi - phi * (hi - lo);
  double x2 = lo + phi * (hi - lo);
  double f1 = Gcv(points, std::pow(10.0, x1));
  double f2 = Gcv(points, std::pow(10.0, x2));
  for (int iter = 0; iter < 30; ++iter) {
    if (f1 <= f2) {
      hi = x2;
      x2 = x1;
      f2 = f1;
      x1 = hi - phi * (hi - lo);
      f1 = Gcv(points, std::pow(10.0, x1));
    } else {
      lo = x1;
      x1 = x2;
      f1 = f2;
      x2 = lo + phi * (hi - lo);
      f2 = Gcv(points, std::pow(10.0, x2));
    }
  }
  double log_lambda = 0.5 * (lo + hi);
  if (best_score < std::min(f1, f2)) log_lambda = kLogMin + step * best;
  return FitWithLambda(start_time, points, std::pow(10.0, log_lambda));
}

SmoothingSpline SmoothingSpline::FitWithLambda(double start_time,
                                               const std::vector<Eigen::Vector2d>& points,
                                               double lambda) {
  assert(points.size() >= 3 && lambda >= 0.0);
  const ReinschSolve s = Solve(points, lambda, false);
  const int n = static_cast<int>(points.size());
  SmoothingSpline spline;
  spline.start_time_ = start_time;
  spline.lambda_ = lambda;
  spline.pieces_.resize(static_cast<std::size_t>(n - 1));
  // gamma at knot i (natural ends: zero at the first and last knot).
  auto gamma = [&](int i) -> Eigen::Vector2d {
    if (i <= 0 || i >= n - 1) return Eigen::Vector2d::Zero();
    return s.gamma[static_cast<std::size_t>(i - 1)];
  };
  for (int i = 0; i + 1 < n; ++i) {
    const Eigen::Vector2d& f0 = s.fitted[static_cast<std::size_t>(i)];
    const Eigen::Vector2d& f1 = s.fitted[static_cast<std::size_t>(i + 1)];
    const Eigen::Vector2d g0 = gamma(i);
    const Eigen::Vector2d g1 = gamma(i + 1);
    auto& c = spline.pieces_[static_cast<std::size_t>(i)];
    c[0] = f0;
    c[1] = (f1 - f0) - (2.0 * g0 + g1) / 6.0;
    c[2] = 0.5 * g0;
    c[3] = (g1 - g0) / 6.0;
  }
  return spline;
}

Eigen::Vector2d SmoothingSpline::Evaluate(double t, int derivative) const {
  assert(!pieces_.empty());
  const double local = std::clamp(t - start_time_, 0.0, static_cast<double>(PieceCount()));
  const int i = std::min(PieceCount() - 1, static_cast<int>(std::floor(local)));
  const double u = local - i;
  const auto& c = pieces_[static_cast<std::size_t>(i)];
  switch (derivative) {
    case 0:
      return c[0] + u * (c[1] + u * (c[2] + u * c[3]));
    case 1:
      return c[1] + u * (2.0 * c[2] + u * 3.0 * c[3]);
    case 2:
      return 2.0 * c[2] + 6.0 * u * c[3];
    case 3:
      return 6.0 * c[3];
    default:
      return Eigen::Vector2d::Zero();
  }
}

}  // namespace swan::plan
