// The C^2 fit of the filter's waypoints for export: the clamped cubic spline through positions
// sampled at a uniform rate (the MPC waypoints of eq. 17).
#pragma once

#include <Eigen/Core>
#include <span>

#include "core/model/piecewise_polynomial.h"

namespace swan::safety {

// The cubic spline with knots t_i = begin_s + i dt through `positions` (at least two), with
// first derivatives start_velocity and end_velocity at the ends: C^2 everywhere, degree 3,
// positions.size() - 1 pieces. dt > 0.
PiecewisePolynomial FitClampedCubic(std::span<const Eigen::Vector3d> positions, double begin_s,
                                    double dt, const Eigen::Vector3d& start_velocity,
                                    const Eigen::Vector3d& end_velocity);

}  // namespace swan::safety
