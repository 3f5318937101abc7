#include "core/safety/verify/taylor.h"

#include <algorithm>
#include <cmath>

namespace swan::safety::internal {

Eigen::Vector3d TaylorModel::Value(double s) const {
  Eigen::Vector3d v = b[static_cast<std::size_t>(degree)];
  for (int m = degree - 1; m >= 0; --m) v = v * s + b[static_cast<std::size_t>(m)];
  return v;
}

TaylorModel TaylorModel::Derivative(int order) const {
  TaylorModel d;
  if (order > degree) {
    d.degree = 0;
    d.b[0].setZero();
    return d;
  }
  d.degree = degree - order;
  for (int k = 0; k <= d.degree; ++k) {
    // d^order/ds^order of b_m s^m contributes m!/(m - order)! b_m s^(m - order), m = k + order.
    double falling = 1.0;
    for (int j = 0; j < order; ++j) falling *= static_cast<double>(k + order - j);
    d.b[static_cast<std::size_t>(k)] = falling * b[static_cast<std::size_t>(k + order)];
  }
  return d;
}

TaylorModel TaylorModel::Shifted(double s0) const {
  // Repeated synthetic division by (s - s0) (Horner's Taylor shift), O(degree^2).
  TaylorModel q = *this;
  for (int i = 0; i < degree; ++i) {
    for (int k = degree - 1; k >= i; --k) {
      q.b[static_cast<std::size_t>(k)] += s0 * q.b[static_cast<std::size_t>(k) + 1];
    }
  }
  return q;
}

TaylorModel TaylorModel::Scaled(const Eigen::Vector3d& scale) const {
  TaylorModel q = *this;
  for (int m = 0; m <= degree; ++m) {
    q.b[static_cast<std::size_t>(m)] = q.b[static_cast<std::size_t>(m)].cwiseProduct(scale);
  }
  return q;
}

TaylorModel TaylorModel::Minus(const TaylorModel& other) const {
  TaylorModel q;
  q.degree = std::max(degree, other.degree);
  for (int m = 0; m <= q.degree; ++m) {
    const auto k = static_cast<std::size_t>(m);
    const Eigen::Vector3d mine = m <= degree ? b[k] : Eigen::Vector3d::Zero();
    const Eigen::Vector3d theirs = m <= other.degree ? other.b[k] : Eigen::Vector3d::Zero();
    q.b[k] = mine - theirs;
  }
  return q;
}

double TaylorModel::Remainder(double w) const {
  double sum = 0.0;
  double power = w * w;
  for (int m = 2; m <= degree; ++m) {
    sum += b[static_cast<std::size_t>(m)].norm() * power;
    power *= w;
  }
  return sum;
}

Eigen::Vector3d TaylorModel::AxisRemainder(double w) const {
  Eigen::Vector3d sum = Eigen::Vector3d::Zero();
  double power = w * w;
  for (int m = 2; m <= degree; ++m) {
    sum += b[static_cast<std::size_t>(m)].cwiseAbs() * power;
    power *= w;
  }
  return sum;
}

double TaylorModel::SlopeBound(double w) const {
  double sum = 0.0;
  double power = 1.0;
  for (int m = 1; m <= degree; ++m) {
    sum += static_cast<double>(m) * b[static_cast<std::size_t>(m)].norm() * power;
    power *= w;
  }
  return sum;
}

TaylorModel LocalModel(const PiecewisePolynomial& path, int piece, double t) {
  TaylorModel model;
  if (piece < 0) {
    model.degree = 0;
    model.b[0] = path.Evaluate(piece == kHoldBefore ? path.StartTime() : path.EndTime());
    return model;
  }
  model.degree = path.Degree();
  for (int axis = 0; axis < 3; ++axis) {
    for (int m = 0; m <= model.degree; ++m) {
      model.b[static_cast<std::size_t>(m)][axis] = path.Coefficient(piece, axis, m);
    }
  }
  const double tau = t - path.Breakpoints()[static_cast<std::size_t>(piece)];
  return tau == 0.0 ? model : model.Shifted(tau);
}

}  // namespace swan::safety::internal
