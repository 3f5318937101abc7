// Cubic smoothing splines with the smoothing weight chosen by generalised cross-validation: the
// first step of the paper's preprocessing ("Show Planning": a regularised least-squares fit that
// penalises acceleration, lambda by GCV [37]).
//
// Samples are 2-D points at consecutive integer times (video frames) t_i = start + i. The fit is
// the natural cubic spline f minimising
//   sum_i ||y_i - f(t_i)||^2 + lambda * integral ||f''(t)||^2 dt,
// one lambda for both axes, solved in O(n) with the Reinsch formulation (Green & Silverman,
// "Nonparametric Regression and Generalized Linear Models", ch. 2): (R + lambda Q^T Q) gamma =
// Q^T y, f = y - lambda Q gamma, with R tridiagonal and Q^T Q pentadiagonal. The GCV score
//   GCV(lambda) = n * RSS(lambda) / tr(I - A(lambda))^2
// needs the band of (R + lambda Q^T Q)^{-1}, computed in O(n) from its LDL^T factors
// (Hutchinson & de Hoog 1985).
#pragma once

#include <Eigen/Core>
#include <array>
#include <vector>

namespace swan::plan {

class SmoothingSpline {
 public:
  SmoothingSpline() = default;

  // Fits `points` (at least 3) sampled at times start_time + 0, 1, 2, ... The GCV minimum is
  // searched over lambda in [1e-6, 1e6] (time unit squared-cubed: the unit sample spacing).
  static SmoothingSpline Fit(double start_time, const std::vector<Eigen::Vector2d>& points);
  // As Fit, with a fixed lambda >= 0 (0 interpolates).
  static SmoothingSpline FitWithLambda(double start_time,
                                       const std::vector<Eigen::Vector2d>& points, double lambda);
  // The GCV score of a fit of `points` with `lambda` (for tests and diagnostics).
  static double GcvScore(const std::vector<Eigen::Vector2d>& points, double lambda);

  [[nodiscard]] double StartTime() const { return start_time_; }
  [[nodiscard]] double EndTime() const { return start_time_ + static_cast<double>(PieceCount()); }
  [[nodiscard]] int PieceCount() const { return static_cast<int>(pieces_.size()); }
  [[nodiscard]] double Lambda() const { return lambda_; }
  // The derivative (0, 1, 2, 3) at time t, clamped to [StartTime, EndTime] (no extrapolation).
  [[nodiscard]] Eigen::Vector2d Evaluate(double t, int derivative = 0) const;
  // Power-basis coefficients c_0..c_3 of piece i in local time tau = t - (start + i).
  [[nodiscard]] const std::array<Eigen::Vector2d, 4>& Piece(int i) const {
    return pieces_[static_cast<std::size_t>(i)];
  }

 private:
  double start_time_ = 0.0;
  double lambda_ = 0.0;
  std::vector<std::array<Eigen::Vector2d, 4>> pieces_;
};

}  // namespace swan::plan
