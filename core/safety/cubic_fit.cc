#include "core/safety/cubic_fit.h"

#include <cassert>
#include <vector>

namespace swan::safety {

PiecewisePolynomial FitClampedCubic(std::span<const Eigen::Vector3d> q, double begin_s, double dt,
                                    const Eigen::Vector3d& v0, const Eigen::Vector3d& vn) {
  assert(q.size() >= 2 && dt > 0.0);
  const int n = static_cast<int>(q.size()) - 1;  // pieces
  const auto at = [&](int i) -> const Eigen::Vector3d& { return q[static_cast<std::size_t>(i)]; };
  // Second derivatives M_i from the clamped-spline tridiagonal system, solved with the Thomas
  // algorithm (diagonally dominant: no pivoting needed).
  std::vector<double> sub(static_cast<std::size_t>(n) + 1, 1.0);
  std::vector<double> diag(static_cast<std::size_t>(n) + 1, 4.0);
  std::vector<double> sup(static_cast<std::size_t>(n) + 1, 1.0);
  std::vector<Eigen::Vector3d> rhs(static_cast<std::size_t>(n) + 1);
  diag[0] = 2.0;
  diag[static_cast<std::size_t>(n)] = 2.0;
  rhs[0] = 6.0 / dt * ((at(1) - at(0)) / dt - v0);
  rhs[static_cast<std::size_t>(n)] = 6.0 / dt * (vn - (at(n) - at(n - 1)) / dt);
  for (int i = 1; i < n; ++i) {
    rhs[static_cast<std::size_t>(i)] = 6.0 / (dt * dt) * (at(i + 1) - 2.0 * at(i) + at(i - 1));
  }
  for (int i = 1; i <= n; ++i) {
    const auto u = static_cast<std::size_t>(i);
    const double w = sub[u] / diag[u - 1];
    diag[u] -= w * sup[u - 1];
    rhs[u] -= w * rhs[u - 1];
  }
  std::vector<Eigen::Vector3d> m(static_cast<std::size_t>(n) + 1);
  m[static_cast<std::size_t>(n)] =
      rhs[static_cast<std::size_t>(n)] / diag[static_cast<std::size_t>(n)];
  for (int i = n - 1; i >= 0; --i) {
    const auto u = static_cast<std::size_t>(i);
    m[u] = (rhs[u] - sup[u] * m[u + 1]) / diag[u];
  }
  std::vector<double> breaks(static_cast<std::size_t>(n) + 1);
  std::vector<double> coeffs(static_cast<std::size_t>(n) * 3 * 4);
  for (int i = 0; i <= n; ++i) breaks[static_cast<std::size_t>(i)] = begin_s + i * dt;
  for (int i = 0; i < n; ++i) {
    const auto u = static_cast<std::size_t>(i);
    const Eigen::Vector3d slope = (at(i + 1) - at(i)) / dt - dt * (2.0 * m[u] + m[u + 1]) / 6.0;
    for (int a = 0; a < 3; ++a) {
      const std::size_t o = (u * 3 + static_cast<std::size_t>(a)) * 4;
      coeffs[o] = at(i)[a];
      coeffs[o + 1] = slope[a];
      coeffs[o + 2] = 0.5 * m[u][a];
      coeffs[o + 3] = (m[u + 1][a] - m[u][a]) / (6.0 * dt);
    }
  }
  return PiecewisePolynomial(3, std::move(breaks), std::move(coeffs));
}

}  // namespace swan::safety
