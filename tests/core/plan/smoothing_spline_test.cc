#include "core/plan/smoothing_spline.h"

#include <gtest/gtest.h>

#include <Eigen/Dense>
#include <cmath>

#include "core/common/rng.h"

namespace swan::plan {
namespace {

constexpr double kExact = 1e-9;

std::vector<Eigen::Vector2d> NoisyCurve(int n, double noise, std::uint64_t seed) {
  Rng rng(seed);
  std::vector<Eigen::Vector2d> pts;
  for (int i = 0; i < n; ++i) {
    const double t = i;
    pts.emplace_back(10.0 * std::sin(0.1 * t) + rng.Normal(0.0, noise),
                     0.02 * t * t + rng.Normal(0.0, noise));
  }
  return pts;
}

// The dense reference: A(lambda) = (I + lambda Q R^{-1} Q^T)^{-1}, GCV = n RSS / tr(I - A)^2.
double DenseGcv(const std::vector<Eigen::Vector2d>& y, double lambda) {
  const int n = static_cast<int>(y.size());
  const int m = n - 2;
  Eigen::MatrixXd q = Eigen::MatrixXd::Zero(n, m);
  Eigen::MatrixXd r = Eigen::MatrixXd::Zero(m, m);
  for (int j = 0; j < m; ++j) {
    q(j, j) = 1.0;
    q(j + 1, j) = -2.0;
    q(j + 2, j) = 1.0;
    r(j, j) = 2.0 / 3.0;
    if (j + 1 < m) r(j, j + 1) = r(j + 1, j) = 1.0 / 6.0;
  }
  const Eigen::MatrixXd k = q * r.inverse() * q.transpose();
  const Eigen::MatrixXd a = (Eigen::MatrixXd::Identity(n, n) + lambda * k).inverse();
  double rss = 0.0;
  for (int axis = 0; axis < 2; ++axis) {
    Eigen::VectorXd v(n);
    for (int i = 0; i < n; ++i) v(i) = y[static_cast<std::size_t>(i)][axis];
    rss += (v - a * v).squaredNorm();
  }
  const double tr = n - a.trace();
  return n * rss / (tr * tr);
}

TEST(SmoothingSplineTest, BandedGcvScoreEqualsTheDenseComputation) {
  const auto pts = NoisyCurve(17, 0.5, 3);
  for (double lambda : {1e-3, 0.1, 1.0, 30.0, 1e4}) {
    const double banded = SmoothingSpline::GcvScore(pts, lambda);
    const double dense = DenseGcv(pts, lambda);
    EXPECT_NEAR(banded, dense, 1e-7 * dense) << "lambda " << lambda;
  }
}

TEST(SmoothingSplineTest, ZeroLambdaInterpolatesTheSamples) {
  const auto pts = NoisyCurve(12, 1.0, 5);
  const auto spline = SmoothingSpline::FitWithLambda(4.0, pts, 0.0);
  for (int i = 0; i < 12; ++i) {
    EXPECT_LT((spline.Evaluate(4.0 + i) - pts[static_cast<std::size_t>(i)]).norm(), 1e-8);
  }
}

TEST(SmoothingSplineTest, TheFitIsTwiceContinuouslyDifferentiableAtEveryKnot) {
  const auto spline = SmoothingSpline::Fit(0.0, NoisyCurve(30, 0.3, 7));
  for (int i = 1; i < spline.PieceCount(); ++i) {
    for (int d = 0; d <= 2; ++d) {
      const auto& left = spline.Piece(i - 1);
      Eigen::Vector2d end = Eigen::Vector2d::Zero();
      if (d == 0) end = left[0] + left[1] + left[2] + left[3];
      if (d == 1) end = left[1] + 2.0 * left[2] + 3.0 * left[3];
      if (d == 2) end = 2.0 * left[2] + 6.0 * left[3];
      EXPECT_LT((end - spline.Evaluate(i, d)).norm(), kExact * 1e3) << "knot " << i << " d " << d;
    }
  }
  // Natural ends.
  EXPECT_LT(spline.Evaluate(0.0, 2).norm(), kExact);
  EXPECT_LT(spline.Evaluate(spline.EndTime(), 2).norm(), kExact);
}

TEST(SmoothingSplineTest, GcvSmoothingRecoversTheCurveBetterThanTheNoisySamples) {
  constexpr double kNoise = 0.5;
  const int n = 60;
  const auto noisy = NoisyCurve(n, kNoise, 11);
  const auto clean = NoisyCurve(n, 0.0, 11);
  const auto spline = SmoothingSpline::Fit(0.0, noisy);
  double err_fit = 0.0;
  double err_raw = 0.0;
  for (int i = 0; i < n; ++i) {
    err_fit += (spline.Evaluate(i) - clean[static_cast<std::size_t>(i)]).squaredNorm();
    err_raw +=
        (noisy[static_cast<std::size_t>(i)] - clean[static_cast<std::size_t>(i)]).squaredNorm();
  }
  EXPECT_LT(err_fit, 0.5 * err_raw);
  EXPECT_GT(spline.Lambda(), 1e-6);
  // The chosen lambda is (near) the GCV minimum.
  const double best = SmoothingSpline::GcvScore(noisy, spline.Lambda());
  for (double f : {0.3, 3.0})
    EXPECT_LE(best, SmoothingSpline::GcvScore(noisy, spline.Lambda() * f));
}

}  // namespace
}  // namespace swan::plan
