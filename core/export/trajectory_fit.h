// Fitting a drone's path with degree-7 Bezier segments for the Crazyflie trajectory formats.
//
// The fit covers [begin_s, begin_s + round((end_s - begin_s) * 1000) ms] with segments whose
// durations are whole milliseconds (knots on a `knot_step_ms` grid), so the compressed format's
// integer durations sum exactly. Each segment interpolates the path's position, velocity and
// acceleration at both knots (the three outer control points at each end; the fitted trajectory
// is C^2 wherever the path is), and its two middle control points minimise the squared distance
// to the path at interior samples. Segments are grown greedily (doubling, then bisection) to the
// longest one whose distance to the path, checked every `check_step_s`, stays within
// `tolerance_m`, never longer than `max_segment_ms` and, where any fits, not shorter than
// `min_segment_ms` nor leaving a shorter remainder.
#pragma once

#include <Eigen/Core>
#include <array>
#include <limits>
#include <vector>

#include "core/common/error.h"
#include "core/model/piecewise_polynomial.h"

namespace swan::export_ {

struct FitOptions {
  double tolerance_m = 0.008;
  int knot_step_ms = 10;
  // Below the compressed format's 65.535 s limit.
  int max_segment_ms = 65000;
  // Segments are at least this long where the path allows (the last one too: a short remainder
  // is merged into the segment before it). Quantised control points (1 mm in the compressed
  // format) change the acceleration by up to 4 n (n - 1) delta / T^2: 0.34 m/s^2 at 0.5 s, but
  // 34 m/s^2 at 50 ms, so short segments would break the limits the show was certified for.
  int min_segment_ms = 500;
  // No segment dips more than 1 mm below this height (the ground of the flight volume): a
  // septic overshooting a landing by its fit tolerance would leave the geofence.
  double floor_z_m = -std::numeric_limits<double>::infinity();
  double check_step_s = 0.02;
};

struct BezierSegment {
  int duration_ms = 0;
  // P_0 .. P_7 in metres.
  std::array<Eigen::Vector3d, 8> control;
};

struct FittedPath {
  double begin_s = 0.0;
  std::vector<BezierSegment> segments;  // empty when the window is shorter than 1 ms
  Eigen::Vector3d start_m = Eigen::Vector3d::Zero();
  // The largest distance to the path found at the check samples, and where (show time).
  double max_error_m = 0.0;
  double max_error_time_s = 0.0;
};

// kInfeasible naming the time when even a `knot_step_ms` segment cannot follow the path within
// the tolerance (a discontinuous path); kInvalidArgument for an empty path or end < begin.
Expected<FittedPath> FitSepticBezier(const PiecewisePolynomial& path, double begin_s, double end_s,
                                     const FitOptions& options);

// Power-basis coefficients c_0..c_7 (local time in seconds) of one axis of a degree-7 Bezier
// lasting `duration_s`.
std::array<double, 8> BezierToPower(const std::array<double, 8>& control, double duration_s);
// The point of a degree-7 Bezier at s in [0, 1] (de Casteljau).
Eigen::Vector3d EvaluateBezier(const std::array<Eigen::Vector3d, 8>& control, double s);

}  // namespace swan::export_
