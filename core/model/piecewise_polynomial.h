// A piecewise polynomial 3-D trajectory: position in metres (world frame, DESIGN.md §5) as a
// function of show time in seconds.
//
// Breakpoints t_0 < t_1 < ... < t_m delimit m pieces. Piece i covers [t_i, t_{i+1}) (the last
// piece also covers t_m) and holds, for each axis a in {x, y, z}, power-basis coefficients
// c_{i,a,0..n} of degree n in local time tau = t - t_i:
//   p_a(t) = sum_k c_{i,a,k} tau^k.
// Coefficients are stored piece-major, then axis, then power: index (i * 3 + a) * (n + 1) + k,
// which is also the layout of the (pieces, 3, n + 1) coefficients.npy array of show artifacts.
//
// Outside [t_0, t_m] the trajectory holds still: the position is the end point of the range and
// every derivative is zero.
#pragma once

#include <Eigen/Core>
#include <cstddef>
#include <span>
#include <vector>

#include "core/common/error.h"

namespace swan {

class PiecewisePolynomial {
 public:
  // No pieces; Evaluate returns zero and Validate fails.
  PiecewisePolynomial() = default;
  // `breakpoints` (m + 1 values) and `coefficients` (m * 3 * (degree + 1) values, layout above).
  // The sizes must agree (asserted); the values are checked by Validate().
  PiecewisePolynomial(int degree, std::vector<double> breakpoints,
                      std::vector<double> coefficients);

  // The constant trajectory at `position` over [begin_s, end_s] (begin_s < end_s), of `degree`.
  static PiecewisePolynomial Constant(const Eigen::Vector3d& position, double begin_s, double end_s,
                                      int degree = 0);

  [[nodiscard]] int Degree() const { return degree_; }
  [[nodiscard]] int PieceCount() const;
  [[nodiscard]] bool Empty() const { return PieceCount() == 0; }
  // t_0 and t_m; 0 when empty.
  [[nodiscard]] double StartTime() const;
  [[nodiscard]] double EndTime() const;
  [[nodiscard]] std::span<const double> Breakpoints() const { return breakpoints_; }
  [[nodiscard]] std::span<const double> Coefficients() const { return coefficients_; }
  // c_{piece, axis, power}.
  [[nodiscard]] double Coefficient(int piece, int axis, int power) const;

  // The piece whose interval contains t (binary search), clamped to [0, PieceCount() - 1].
  // Requires a non-empty polynomial.
  [[nodiscard]] int PieceIndex(double t) const;
  // The `derivative`-th time derivative (0: position m, 1: velocity m/s, 2: acceleration m/s^2,
  // 3: jerk m/s^3; any derivative >= 0 is allowed) at time t seconds.
  [[nodiscard]] Eigen::Vector3d Evaluate(double t, int derivative = 0) const;
  // The largest jump, over interior breakpoints, between the `derivative`-th derivative at the
  // end of one piece and at the start of the next (Euclidean norm). 0 for C^k continuity up to
  // rounding; 0 with fewer than two pieces.
  [[nodiscard]] double MaxJump(int derivative) const;

  // kInvalidArgument naming the fault: degree negative or above kMaxDegree, fewer than two
  // breakpoints, breakpoints not finite and strictly increasing, a coefficient count that does
  // not match, or a non-finite coefficient.
  [[nodiscard]] Expected<void> Validate() const;

  // Above this degree power-basis evaluation loses too much precision to be useful.
  static constexpr int kMaxDegree = 15;

 private:
  // Index of c_{piece, axis, 0} in coefficients_.
  [[nodiscard]] std::size_t CoefficientOffset(int piece, int axis) const {
    return (static_cast<std::size_t>(piece) * 3 + static_cast<std::size_t>(axis)) *
           (static_cast<std::size_t>(degree_) + 1);
  }
  // The derivative of piece `piece` at local time tau.
  [[nodiscard]] Eigen::Vector3d EvaluatePiece(int piece, double tau, int derivative) const;

  int degree_ = 0;
  std::vector<double> breakpoints_;
  std::vector<double> coefficients_;
};

}  // namespace swan
