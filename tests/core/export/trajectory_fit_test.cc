#include "core/export/trajectory_fit.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <limits>
#include <utility>

#include "tests/core/export/export_test_show.h"

namespace swan::export_ {
namespace {

constexpr double kToleranceM = 0.005;
// Position, velocity and acceleration match at knots up to rounding.
constexpr double kKnotMatch = 1e-6;

TEST(TrajectoryFitTest, EverySegmentStaysWithinTheToleranceOfThePath) {
  const SafeShow safe = testing::MakeTestSafeShow({.drones = 2});
  const PiecewisePolynomial& path = safe.show.drones[1].path;
  FitOptions options;
  options.tolerance_m = kToleranceM;
  auto fit = FitSepticBezier(path, 1.9, 22.1, options);
  ASSERT_TRUE(fit) << fit.error().message;
  ASSERT_FALSE(fit->segments.empty());
  // Degree-7 segments replace many 8 Hz cubic pieces.
  EXPECT_LT(fit->segments.size(), static_cast<std::size_t>(path.PieceCount()) / 4);
  long total_ms = 0;
  double t = 1.9;
  double worst = 0.0;
  for (const BezierSegment& seg : fit->segments) {
    if (&seg != &fit->segments.back()) {
      EXPECT_EQ(seg.duration_ms % options.knot_step_ms, 0);
    }
    const double T = seg.duration_ms / 1000.0;
    for (int k = 0; k <= 200; ++k) {
      const double s = k / 200.0;
      worst = std::max(worst, (EvaluateBezier(seg.control, s) - path.Evaluate(t + s * T)).norm());
    }
    // C^2 at the knots: the control points follow the path's derivatives.
    EXPECT_LT((seg.control[0] - path.Evaluate(t)).norm(), kKnotMatch);
    EXPECT_LT((7.0 * (seg.control[1] - seg.control[0]) / T - path.Evaluate(t, 1)).norm(),
              kKnotMatch);
    t += T;
    total_ms += seg.duration_ms;
  }
  EXPECT_EQ(total_ms, 20200);
  EXPECT_LE(worst, kToleranceM * 1.05);  // between the check samples the error may creep
  EXPECT_LE(fit->max_error_m, kToleranceM);
}

// Samples the fitted segments and returns the lowest height and the longest segment.
std::pair<double, int> LowestPointAndLongestSegment(const FittedPath& fit) {
  double lowest = std::numeric_limits<double>::infinity();
  int longest = 0;
  for (const BezierSegment& seg : fit.segments) {
    longest = std::max(longest, seg.duration_ms);
    for (int k = 0; k <= 400; ++k) {
      lowest = std::min(lowest, EvaluateBezier(seg.control, k / 400.0).z());
    }
  }
  return {lowest, longest};
}

TEST(TrajectoryFitTest, MinimumSegmentsAndNoDipBelowTheFloor) {
  // Every landing of the test show touches the ground at z = 0 and stays there.
  const SafeShow safe = testing::MakeTestSafeShow({.drones = 1, .duration_s = 30.0});
  const PiecewisePolynomial& path = safe.show.drones[0].path;
  FitOptions options;
  options.tolerance_m = 0.0085;  // the export's default bound less its quantisation margin
  options.floor_z_m = 0.0;
  auto fit = FitSepticBezier(path, 0.0, 30.0, options);
  ASSERT_TRUE(fit) << fit.error().message;
  const auto [lowest, longest] = LowestPointAndLongestSegment(*fit);
  EXPECT_GE(lowest, -0.001);
  // Every segment but the last lasts at least min_segment_ms (none is a short remainder).
  for (std::size_t i = 0; i + 1 < fit->segments.size(); ++i) {
    EXPECT_GE(fit->segments[i].duration_ms, options.min_segment_ms) << "segment " << i;
  }
  EXPECT_GT(longest, options.min_segment_ms);
}

TEST(TrajectoryFitTest, AStillPathIsOneSegmentPerMaximumDuration) {
  const auto path = PiecewisePolynomial::Constant({1, 2, 3}, 0.0, 150.0, 3);
  auto fit = FitSepticBezier(path, 0.0, 150.0, FitOptions{});
  ASSERT_TRUE(fit);
  ASSERT_EQ(fit->segments.size(), 3u);
  EXPECT_EQ(fit->segments[0].duration_ms, 65000);
  EXPECT_EQ(fit->segments[2].duration_ms, 20000);
}

TEST(TrajectoryFitTest, ATeleportingPathCannotBeFitted) {
  // Position jumps by 1 m at t = 1.
  PiecewisePolynomial jump(0, {0.0, 1.0, 2.0}, {0, 0, 0, 1, 0, 0});
  auto fit = FitSepticBezier(jump, 0.0, 2.0, FitOptions{});
  ASSERT_FALSE(fit);
  EXPECT_EQ(fit.error().code, ErrorCode::kInfeasible);
}

TEST(TrajectoryFitTest, BezierToPowerMatchesDeCasteljau) {
  std::array<Eigen::Vector3d, 8> control;
  for (int i = 0; i < 8; ++i)
    control[static_cast<std::size_t>(i)] = Eigen::Vector3d(i * i, -i, std::sin(i));
  std::array<double, 8> x;
  for (std::size_t i = 0; i < 8; ++i) x[i] = control[i].x();
  const double T = 2.5;
  const auto c = BezierToPower(x, T);
  for (double s : {0.0, 0.3, 0.77, 1.0}) {
    double v = 0.0;
    for (int i = 7; i >= 0; --i) v = v * (s * T) + c[static_cast<std::size_t>(i)];
    EXPECT_NEAR(v, EvaluateBezier(control, s).x(), 1e-9);
  }
}

}  // namespace
}  // namespace swan::export_
