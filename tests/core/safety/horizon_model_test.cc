#include "core/safety/horizon_model.h"

#include <gtest/gtest.h>

#include <cmath>

namespace swan::safety {
namespace {

constexpr double kExact = 1e-9;
constexpr int kHorizon = 50;

double Poly(const CoeffVector& c, double t, double duration, int derivative) {
  return BernsteinBasis(t, duration, derivative).dot(c);
}

TEST(HorizonModelTest, ShiftMatrixMovesThePolynomialInTime) {
  const double duration = PolynomialDurationS(kHorizon);
  CoeffVector c;
  for (int j = 0; j < kCoefficientCount; ++j) c[j] = std::sin(0.7 * j) + 0.1 * j;
  const CoeffVector shifted = ShiftMatrix(duration, kModelDtS) * c;
  for (double t : {0.0, 0.4, 2.0, 5.0}) {
    EXPECT_NEAR(Poly(shifted, t, duration, 0), Poly(c, t + kModelDtS, duration, 0), 1e-7);
  }
}

TEST(HorizonModelTest, FixedCoefficientsReproduceValueRateAndSecondRate) {
  const double duration = PolynomialDurationS(kHorizon);
  const Eigen::Vector3d fixed = FixedCoefficients(1.5, -0.3, 0.8, duration);
  CoeffVector c = CoeffVector::Constant(7.0);
  c.head<3>() = fixed;
  EXPECT_NEAR(Poly(c, 0.0, duration, 0), 1.5, kExact);
  EXPECT_NEAR(Poly(c, 0.0, duration, 1), -0.3, kExact);
  EXPECT_NEAR(Poly(c, 0.0, duration, 2), 0.8, 1e-7);
}

TEST(HorizonModelTest, ADroneAtRestOnItsReferenceStaysThereAnywhereInTheShow) {
  // The translation-invariant model: p = r far from the origin must not drift.
  const auto models = CrazyflieClosedLoopModel();
  for (const AxisModel& model : models) {
    const LiftedAxis lifted = LiftAxis(model, kHorizon);
    const double p0 = 57.0;
    const Eigen::Vector3d fixed(p0, p0, p0);
    FreeVector free = FreeVector::Constant(p0);
    const Eigen::VectorXd p = lifted.position.free * free + lifted.position.fixed * fixed +
                              lifted.position.state * Eigen::Vector2d(p0, 0.0);
    EXPECT_NEAR((p.array() - p0).abs().maxCoeff(), 0.0, 1e-9);
  }
}

TEST(HorizonModelTest, TheClosedLoopFollowsAStepInTheReference) {
  const auto models = CrazyflieClosedLoopModel();
  const LiftedAxis lifted = LiftAxis(models[0], kHorizon);
  // Reference jumps to 1 m right after the start (continuity fixes c0..c2 at 0).
  const FreeVector free = FreeVector::Ones();
  const Eigen::VectorXd p = lifted.position.free * free;
  EXPECT_NEAR(p[kHorizon], 1.0, 0.02);
  EXPECT_GT(p[kHorizon / 2], 0.3);
}

}  // namespace
}  // namespace swan::safety
