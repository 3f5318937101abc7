// Taylor models of polynomial trajectories, internal to the verifier (verify.cc).
//
// On a chunk of time [t_c, t_c + w] where a path is one polynomial piece, the path is exactly
//   p(t_c + s) = sum_m b_m s^m,  s in [0, w],
// with vector coefficients b_m = p^(m)(t_c) / m!. Bounds over the chunk follow from the triangle
// inequality: the linear part b_0 + b_1 s is handled exactly and the rest is bounded by
// sum_{m >= 2} ||b_m|| w^m, an error of order w^2, so bisection converges fast.
#pragma once

#include <Eigen/Core>
#include <algorithm>
#include <array>
#include <cstddef>

#include "core/model/piecewise_polynomial.h"

namespace swan::safety::internal {

struct TaylorModel {
  static constexpr int kMaxTerms = PiecewisePolynomial::kMaxDegree + 1;
  int degree = 0;  // highest power held (coefficients above it are zero)
  std::array<Eigen::Vector3d, kMaxTerms> b;

  // sum_m b_m s^m.
  [[nodiscard]] Eigen::Vector3d Value(double s) const;
  // The model of the `order`-th derivative (order >= 0).
  [[nodiscard]] TaylorModel Derivative(int order) const;
  // The model re-expanded about s0: q(s) = p(s0 + s).
  [[nodiscard]] TaylorModel Shifted(double s0) const;
  // Component-wise product with `scale` (to normalised coordinates).
  [[nodiscard]] TaylorModel Scaled(const Eigen::Vector3d& scale) const;
  // this - other (degrees may differ).
  [[nodiscard]] TaylorModel Minus(const TaylorModel& other) const;

  // sum_{m >= 2} ||b_m|| w^m: how far the model can stray from its linear part on [0, w].
  [[nodiscard]] double Remainder(double w) const;
  // The same per axis: sum_{m >= 2} |b_{m,a}| w^m.
  [[nodiscard]] Eigen::Vector3d AxisRemainder(double w) const;
  // An upper bound of ||p'(s)|| over [0, w]: sum_{m >= 1} m ||b_m|| w^(m-1).
  [[nodiscard]] double SlopeBound(double w) const;
};

// Where on the time line a chunk lies relative to the path's breakpoints.
inline constexpr int kHoldBefore = -1;  // before the first breakpoint: at rest at the start
inline constexpr int kHoldAfter = -2;   // after the last breakpoint: at rest at the end

// The model of `path` about time t (which lies in `piece`, or in a hold region).
TaylorModel LocalModel(const PiecewisePolynomial& path, int piece, double t);

// Calls f(start_s, end_s, piece) for the chunks of [a, b] (a <= b) on which `path` is one
// polynomial (or at rest), in time order; a == b gives one chunk of width 0.
template <typename F>
void ForEachChunk(const PiecewisePolynomial& path, double a, double b, F&& f) {
  const auto bp = path.Breakpoints();
  const double first = bp.front();
  const double last = bp.back();
  if (b <= first && a < first) {
    f(a, b, kHoldBefore);
    return;
  }
  if (a >= last && (a > last || b > a)) {
    f(a, b, kHoldAfter);
    return;
  }
  double cur = a;
  if (cur < first) {
    f(cur, first, kHoldBefore);
    cur = first;
  }
  int piece = path.PieceIndex(cur);
  const int count = path.PieceCount();
  if (a == b) {
    f(a, a, piece);
    return;
  }
  while (cur < b && piece < count) {
    const double end = std::min(b, bp[static_cast<std::size_t>(piece) + 1]);
    if (end > cur) f(cur, end, piece);
    cur = std::max(cur, end);
    ++piece;
  }
  if (cur < b) f(cur, b, kHoldAfter);
}

}  // namespace swan::safety::internal
