#include "core/safety/horizon_model.h"

#include <Eigen/LU>
#include <cassert>
#include <cmath>

namespace swan::safety {

std::array<AxisModel, 2> CrazyflieClosedLoopModel() {
  // Reference implementation §1.7 (the YAML `Dynamics` of SWAN's AxSwarm settings):
  //   xy: v+ = -0.4697 p + 0.1497 v + 0.4661 r + 0.8090 dr,  a = -1.4146 p - 2.9154 v + 1.4037 r
  //       + 2.4321 dr;  z: v+ = -0.3973 p + 0.1713 v + 0.3963 r + 0.7288 dr.
  // The identified p and r coefficients differ by 0.3-0.8 %, which makes the identified model
  // depend on the absolute position (at x = 50 m a drone at rest on its reference would be
  // predicted to accelerate by 0.2 m/s^2). A light show spans tens of metres, so we use the mean
  // of each pair: the model then depends on r - p only and is translation invariant.
  // The z acceleration row is not in the reference; we scale the xy A' row by the ratio of the z
  // and xy B rows (an inference: the two loops differ in gain, not in shape).
  AxisModel xy;
  xy.k_p = 0.5 * (0.4697 + 0.4661);
  xy.k_v = 0.1497;
  xy.k_rv = 0.8090;
  xy.c_p = 0.5 * (1.4146 + 1.4037);
  xy.c_v = -2.9154;
  xy.c_rv = 2.4321;
  AxisModel z;
  z.k_p = 0.5 * (0.3973 + 0.3963);
  z.k_v = 0.1713;
  z.k_rv = 0.7288;
  z.c_p = xy.c_p * z.k_p / xy.k_p;
  z.c_v = xy.c_v * (1.0 - z.k_v) / (1.0 - xy.k_v);
  z.c_rv = xy.c_rv * z.k_rv / xy.k_rv;
  return {xy, z};
}

namespace {

double Binomial(int n, int k) {
  double b = 1.0;
  for (int i = 1; i <= k; ++i) b = b * (n - k + i) / i;
  return b;
}

// Bernstein basis of degree m at s in [0, 1] (any real s, for extrapolation).
Eigen::VectorXd Basis(int m, double s) {
  Eigen::VectorXd b(m + 1);
  for (int j = 0; j <= m; ++j) b[j] = Binomial(m, j) * std::pow(s, j) * std::pow(1.0 - s, m - j);
  return b;
}

}  // namespace

CoeffVector BernsteinBasis(double t_s, double duration_s, int derivative) {
  assert(derivative >= 0 && derivative <= 2 && duration_s > 0.0);
  const int n = kBernsteinDegree;
  const double s = t_s / duration_s;
  CoeffVector out = CoeffVector::Zero();
  if (derivative == 0) {
    out = Basis(n, s);
  } else if (derivative == 1) {
    // d/ds b_j^n = n (b_{j-1}^{n-1} - b_j^{n-1}).
    const Eigen::VectorXd lower = Basis(n - 1, s);
    for (int j = 0; j <= n; ++j) {
      const double left = j >= 1 ? lower[j - 1] : 0.0;
      const double right = j <= n - 1 ? lower[j] : 0.0;
      out[j] = n * (left - right) / duration_s;
    }
  } else {
    const Eigen::VectorXd lower = Basis(n - 2, s);
    for (int j = 0; j <= n; ++j) {
      const double a = (j >= 2 && j - 2 <= n - 2) ? lower[j - 2] : 0.0;
      const double b = (j >= 1 && j - 1 <= n - 2) ? lower[j - 1] : 0.0;
      const double c = j <= n - 2 ? lower[j] : 0.0;
      out[j] = n * (n - 1) * (a - 2.0 * b + c) / (duration_s * duration_s);
    }
  }
  return out;
}

Eigen::Vector3d FixedCoefficients(double r, double dr, double ddr, double duration_s) {
  // r(0) = c0, r'(0) = n/T (c1 - c0), r''(0) = n(n-1)/T^2 (c2 - 2 c1 + c0).
  const double n = kBernsteinDegree;
  const double c0 = r;
  const double c1 = c0 + dr * duration_s / n;
  const double c2 = ddr * duration_s * duration_s / (n * (n - 1.0)) + 2.0 * c1 - c0;
  return {c0, c1, c2};
}

Eigen::Matrix<double, kCoefficientCount, kCoefficientCount> ShiftMatrix(double duration_s,
                                                                        double shift_s) {
  // Interpolate at Chebyshev nodes: E0 S = E1, with E0 the basis at the nodes and E1 the basis at
  // the shifted nodes. Exact for degree-10 polynomials up to rounding.
  using Square = Eigen::Matrix<double, kCoefficientCount, kCoefficientCount>;
  Square e0;
  Square e1;
  for (int i = 0; i < kCoefficientCount; ++i) {
    const double x = 0.5 - 0.5 * std::cos(M_PI * (i + 0.5) / kCoefficientCount);
    const double t = x * duration_s;
    e0.row(i) = BernsteinBasis(t, duration_s, 0).transpose();
    e1.row(i) = BernsteinBasis(t + shift_s, duration_s, 0).transpose();
  }
  return e0.fullPivLu().solve(e1);
}

LiftedAxis LiftAxis(const AxisModel& m, int horizon_steps) {
  assert(horizon_steps >= 4);
  const int k_steps = horizon_steps;
  const double duration = PolynomialDurationS(k_steps);
  LiftedAxis out;
  auto init = [](LiftedQuantity& q, int rows) {
    q.free = FreeRows::Zero(rows, kFreeCount);
    q.fixed = RowMatrix::Zero(rows, kFixedCount);
    q.state = RowMatrix::Zero(rows, 2);
  };
  init(out.position, k_steps + 1);
  init(out.velocity, k_steps + 1);
  init(out.acceleration, k_steps);
  init(out.input_accel, k_steps);
  // The state as a linear map of (zeta, s0): rows p, v; columns the 11 coefficients, then p0, v0.
  Eigen::Matrix<double, 2, kCoefficientCount + 2> s =
      Eigen::Matrix<double, 2, kCoefficientCount + 2>::Zero();
  s(0, kCoefficientCount) = 1.0;
  s(1, kCoefficientCount + 1) = 1.0;
  auto store = [](LiftedQuantity& q, int row,
                  const Eigen::Matrix<double, 1, kCoefficientCount + 2>& v) {
    q.fixed.row(row) = v.segment<kFixedCount>(0);
    q.free.row(row) = v.segment<kFreeCount>(kFixedCount);
    q.state.row(row) = v.segment<2>(kCoefficientCount);
  };
  for (int k = 0; k <= k_steps; ++k) {
    store(out.position, k, s.row(0));
    store(out.velocity, k, s.row(1));
    if (k == k_steps) break;
    const double t = k * kModelDtS;
    Eigen::Matrix<double, 1, kCoefficientCount + 2> r =
        Eigen::Matrix<double, 1, kCoefficientCount + 2>::Zero();
    Eigen::Matrix<double, 1, kCoefficientCount + 2> dr = r;
    Eigen::Matrix<double, 1, kCoefficientCount + 2> ddr = r;
    r.head<kCoefficientCount>() = BernsteinBasis(t, duration, 0).transpose();
    dr.head<kCoefficientCount>() = BernsteinBasis(t, duration, 1).transpose();
    ddr.head<kCoefficientCount>() = BernsteinBasis(t, duration, 2).transpose();
    const Eigen::Matrix<double, 1, kCoefficientCount + 2> accel =
        m.c_p * (r - s.row(0)) + m.c_v * s.row(1) + m.c_rv * dr;
    store(out.acceleration, k, accel);
    store(out.input_accel, k, ddr);
    const Eigen::Matrix<double, 1, kCoefficientCount + 2> v_next =
        m.k_p * (r - s.row(0)) + m.k_v * s.row(1) + m.k_rv * dr;
    s.row(0) = s.row(0) + kModelDtS * s.row(1);
    s.row(1) = v_next;
  }
  return out;
}

}  // namespace swan::safety
