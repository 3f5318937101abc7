#include "core/model/piecewise_polynomial.h"

#include <algorithm>
#include <cassert>
#include <cmath>
#include <string>

namespace swan {

PiecewisePolynomial::PiecewisePolynomial(int degree, std::vector<double> breakpoints,
                                         std::vector<double> coefficients)
    : degree_(degree),
      breakpoints_(std::move(breakpoints)),
      coefficients_(std::move(coefficients)) {
  assert(degree_ >= 0);
  assert(breakpoints_.empty() || coefficients_.size() == (breakpoints_.size() - 1) * 3 *
                                                             static_cast<std::size_t>(degree_ + 1));
}

PiecewisePolynomial PiecewisePolynomial::Constant(const Eigen::Vector3d& position, double begin_s,
                                                  double end_s, int degree) {
  const auto stride = static_cast<std::size_t>(degree) + 1;
  std::vector<double> coefficients(3 * stride, 0.0);
  for (std::size_t axis = 0; axis < 3; ++axis) {
    coefficients[axis * stride] = position[static_cast<Eigen::Index>(axis)];
  }
  return PiecewisePolynomial(degree, {begin_s, end_s}, std::move(coefficients));
}

int PiecewisePolynomial::PieceCount() const {
  return breakpoints_.size() < 2 ? 0 : static_cast<int>(breakpoints_.size()) - 1;
}

double PiecewisePolynomial::StartTime() const {
  return breakpoints_.empty() ? 0.0 : breakpoints_.front();
}

double PiecewisePolynomial::EndTime() const {
  return breakpoints_.empty() ? 0.0 : breakpoints_.back();
}

double PiecewisePolynomial::Coefficient(int piece, int axis, int power) const {
  assert(piece >= 0 && piece < PieceCount() && axis >= 0 && axis < 3 && power >= 0 &&
         power <= degree_);
  return coefficients_[CoefficientOffset(piece, axis) + static_cast<std::size_t>(power)];
}

int PiecewisePolynomial::PieceIndex(double t) const {
  assert(!Empty());
  // The first breakpoint greater than t ends t's piece; t_m itself belongs to the last piece.
  const auto upper = std::upper_bound(breakpoints_.begin(), breakpoints_.end(), t);
  const auto index = static_cast<int>(upper - breakpoints_.begin()) - 1;
  return std::clamp(index, 0, PieceCount() - 1);
}

Eigen::Vector3d PiecewisePolynomial::EvaluatePiece(int piece, double tau, int derivative) const {
  Eigen::Vector3d value = Eigen::Vector3d::Zero();
  if (derivative > degree_) return value;
  for (int axis = 0; axis < 3; ++axis) {
    const double* c = &coefficients_[CoefficientOffset(piece, axis)];
    // Horner's scheme on the differentiated polynomial: the coefficient of tau^(k - d) is
    // c_k * k! / (k - d)!.
    double sum = 0.0;
    for (int k = degree_; k >= derivative; --k) {
      double falling = 1.0;
      for (int j = 0; j < derivative; ++j) falling *= k - j;
      sum = sum * tau + c[k] * falling;
    }
    value[axis] = sum;
  }
  return value;
}

Eigen::Vector3d PiecewisePolynomial::Evaluate(double t, int derivative) const {
  assert(derivative >= 0);
  if (Empty()) return Eigen::Vector3d::Zero();
  // Outside the range the vehicle holds its end position, so all derivatives vanish.
  if (t < breakpoints_.front() || t > breakpoints_.back()) {
    if (derivative > 0) return Eigen::Vector3d::Zero();
    t = std::clamp(t, breakpoints_.front(), breakpoints_.back());
  }
  const int piece = PieceIndex(t);
  return EvaluatePiece(piece, t - breakpoints_[static_cast<std::size_t>(piece)], derivative);
}

double PiecewisePolynomial::MaxJump(int derivative) const {
  double jump = 0.0;
  for (int i = 0; i + 1 < PieceCount(); ++i) {
    const auto k = static_cast<std::size_t>(i);
    const Eigen::Vector3d left =
        EvaluatePiece(i, breakpoints_[k + 1] - breakpoints_[k], derivative);
    const Eigen::Vector3d right = EvaluatePiece(i + 1, 0.0, derivative);
    jump = std::max(jump, (left - right).norm());
  }
  return jump;
}

Expected<void> PiecewisePolynomial::Validate() const {
  auto fail = [](std::string message) {
    return MakeError(ErrorCode::kInvalidArgument, "trajectory: " + std::move(message));
  };
  if (degree_ < 0 || degree_ > kMaxDegree) {
    return fail("degree " + std::to_string(degree_) + " is outside [0, " +
                std::to_string(kMaxDegree) + "]");
  }
  if (breakpoints_.size() < 2) return fail("it has fewer than two breakpoints");
  for (std::size_t i = 0; i < breakpoints_.size(); ++i) {
    if (!std::isfinite(breakpoints_[i])) {
      return fail("breakpoint " + std::to_string(i) + " is not finite");
    }
    if (i > 0 && !(breakpoints_[i] > breakpoints_[i - 1])) {
      return fail("breakpoint " + std::to_string(i) + " (" + std::to_string(breakpoints_[i]) +
                  " s) does not come after the previous one (" +
                  std::to_string(breakpoints_[i - 1]) + " s)");
    }
  }
  const std::size_t expected =
      (breakpoints_.size() - 1) * 3 * static_cast<std::size_t>(degree_ + 1);
  if (coefficients_.size() != expected) {
    return fail(std::to_string(coefficients_.size()) + " coefficients given where " +
                std::to_string(expected) + " are needed");
  }
  const auto bad = std::find_if(coefficients_.begin(), coefficients_.end(),
                                [](double c) { return !std::isfinite(c); });
  if (bad != coefficients_.end()) {
    const auto index = bad - coefficients_.begin();
    return fail("a coefficient of piece " +
                std::to_string(static_cast<std::size_t>(index) / CoefficientOffset(1, 0)) +
                " is not finite");
  }
  return {};
}

}  // namespace swan
