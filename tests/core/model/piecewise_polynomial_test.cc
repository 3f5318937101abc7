#include "core/model/piecewise_polynomial.h"

#include <gtest/gtest.h>

#include <limits>

namespace swan {
namespace {

// Evaluation of a cubic in double precision on O(1) values.
constexpr double kEvalTolerance = 1e-12;
// Continuity at a breakpoint: rounding in the re-expanded coefficients.
constexpr double kJumpTolerance = 1e-9;

// p(t) = (1 + 2 tau - tau^2 + 0.5 tau^3, -3 + tau^3, 4 tau) with tau = t - 1 on [1, 3].
PiecewisePolynomial KnownCubic() {
  return PiecewisePolynomial(3, {1.0, 3.0},
                             {1.0, 2.0, -1.0, 0.5,   // x
                              -3.0, 0.0, 0.0, 1.0,   // y
                              0.0, 4.0, 0.0, 0.0});  // z
}

Eigen::Vector3d KnownCubicAt(double t, int derivative) {
  const double u = t - 1.0;
  switch (derivative) {
    case 0:
      return {1 + 2 * u - u * u + 0.5 * u * u * u, -3 + u * u * u, 4 * u};
    case 1:
      return {2 - 2 * u + 1.5 * u * u, 3 * u * u, 4};
    case 2:
      return {-2 + 3 * u, 6 * u, 0};
    default:
      return {3, 6, 0};
  }
}

// Three cubic pieces joined C^2: each piece starts with the value, velocity and acceleration the
// previous one ends with, and picks its own jerk.
PiecewisePolynomial C2Spline() {
  const std::vector<double> breakpoints = {0.0, 1.0, 2.5, 3.0};
  const double jerks[3][3] = {{1.0, -2.0, 0.5}, {-3.0, 1.0, 2.0}, {0.25, 0.0, -1.0}};
  std::vector<double> coefficients;
  Eigen::Vector3d p(0.5, -1.0, 2.0);
  Eigen::Vector3d v(1.0, 0.0, -0.5);
  Eigen::Vector3d a(0.0, 2.0, 1.0);
  for (int i = 0; i < 3; ++i) {
    const double h =
        breakpoints[static_cast<std::size_t>(i) + 1] - breakpoints[static_cast<std::size_t>(i)];
    for (int axis = 0; axis < 3; ++axis) {
      const double c3 = jerks[i][axis] / 6.0;
      coefficients.insert(coefficients.end(), {p[axis], v[axis], a[axis] / 2.0, c3});
      const double p_end = p[axis] + v[axis] * h + a[axis] / 2.0 * h * h + c3 * h * h * h;
      const double v_end = v[axis] + a[axis] * h + 3.0 * c3 * h * h;
      const double a_end = a[axis] + 6.0 * c3 * h;
      p[axis] = p_end;
      v[axis] = v_end;
      a[axis] = a_end;
    }
  }
  return PiecewisePolynomial(3, breakpoints, coefficients);
}

TEST(PiecewisePolynomial, EvaluatesAKnownCubicAndItsDerivatives) {
  const PiecewisePolynomial cubic = KnownCubic();
  ASSERT_TRUE(cubic.Validate());
  EXPECT_EQ(cubic.Degree(), 3);
  EXPECT_EQ(cubic.PieceCount(), 1);
  EXPECT_DOUBLE_EQ(cubic.StartTime(), 1.0);
  EXPECT_DOUBLE_EQ(cubic.EndTime(), 3.0);
  for (const double t : {1.0, 1.3, 2.0, 2.75, 3.0}) {
    for (int d = 0; d <= 3; ++d) {
      EXPECT_LT((cubic.Evaluate(t, d) - KnownCubicAt(t, d)).norm(), kEvalTolerance)
          << "t = " << t << ", derivative " << d;
    }
    EXPECT_EQ(cubic.Evaluate(t, 4), Eigen::Vector3d::Zero());
  }
}

TEST(PiecewisePolynomial, HoldsTheEndPositionsWithZeroDerivativesOutsideItsRange) {
  const PiecewisePolynomial cubic = KnownCubic();
  EXPECT_LT((cubic.Evaluate(-5.0) - KnownCubicAt(1.0, 0)).norm(), kEvalTolerance);
  EXPECT_LT((cubic.Evaluate(10.0) - KnownCubicAt(3.0, 0)).norm(), kEvalTolerance);
  for (int d = 1; d <= 3; ++d) {
    EXPECT_EQ(cubic.Evaluate(0.999, d), Eigen::Vector3d::Zero());
    EXPECT_EQ(cubic.Evaluate(3.001, d), Eigen::Vector3d::Zero());
  }
}

TEST(PiecewisePolynomial, IsContinuousUpToTheSecondDerivativeWhenBuiltC2) {
  const PiecewisePolynomial spline = C2Spline();
  ASSERT_TRUE(spline.Validate());
  EXPECT_EQ(spline.PieceCount(), 3);
  for (int d = 0; d <= 2; ++d) EXPECT_LT(spline.MaxJump(d), kJumpTolerance) << "derivative " << d;
  EXPECT_GT(spline.MaxJump(3), 1.0);

  constexpr double kStep = 1e-7;
  // A C^2 curve moves by O(step) in value and velocity across a breakpoint.
  constexpr double kNearTolerance = 1e-5;
  for (const double t : {1.0, 2.5}) {
    for (int d = 0; d <= 2; ++d) {
      EXPECT_LT((spline.Evaluate(t - kStep, d) - spline.Evaluate(t + kStep, d)).norm(),
                kNearTolerance)
          << "t = " << t << ", derivative " << d;
    }
  }
}

TEST(PiecewisePolynomial, FindsThePieceByBinarySearch) {
  const PiecewisePolynomial spline = C2Spline();
  EXPECT_EQ(spline.PieceIndex(-1.0), 0);
  EXPECT_EQ(spline.PieceIndex(0.0), 0);
  EXPECT_EQ(spline.PieceIndex(0.999), 0);
  EXPECT_EQ(spline.PieceIndex(1.0), 1);
  EXPECT_EQ(spline.PieceIndex(2.5), 2);
  EXPECT_EQ(spline.PieceIndex(3.0), 2);
  EXPECT_EQ(spline.PieceIndex(7.0), 2);
  // At a breakpoint the later piece is evaluated at its local time 0.
  EXPECT_DOUBLE_EQ(spline.Evaluate(1.0).x(), spline.Coefficient(1, 0, 0));
}

TEST(PiecewisePolynomial, BuildsConstantTrajectories) {
  const Eigen::Vector3d p(1.0, 2.0, 3.0);
  const PiecewisePolynomial hover = PiecewisePolynomial::Constant(p, 0.0, 4.0, 5);
  ASSERT_TRUE(hover.Validate());
  EXPECT_EQ(hover.Degree(), 5);
  EXPECT_EQ(hover.Evaluate(2.0), p);
  EXPECT_EQ(hover.Evaluate(2.0, 1), Eigen::Vector3d::Zero());
}

TEST(PiecewisePolynomial, ValidateRejectsUnorderedBreakpointsAndNonFiniteCoefficients) {
  EXPECT_FALSE(PiecewisePolynomial().Validate());
  EXPECT_FALSE(PiecewisePolynomial(0, {1.0, 1.0}, {0.0, 0.0, 0.0}).Validate());
  EXPECT_FALSE(PiecewisePolynomial(0, {2.0, 1.0}, {0.0, 0.0, 0.0}).Validate());
  EXPECT_FALSE(
      PiecewisePolynomial(0, {0.0, 1.0}, {0.0, std::numeric_limits<double>::infinity(), 0.0})
          .Validate());
  EXPECT_FALSE(
      PiecewisePolynomial(0, {0.0, std::numeric_limits<double>::quiet_NaN()}, {0.0, 0.0, 0.0})
          .Validate());
  EXPECT_EQ(PiecewisePolynomial().Evaluate(1.0), Eigen::Vector3d::Zero());
}

}  // namespace
}  // namespace swan
