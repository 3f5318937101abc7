#include "core/common/rng.h"

#include <gtest/gtest.h>

#include <cmath>
#include <vector>

namespace swan {
namespace {

TEST(Rng, TheSameSeedGivesTheSameSequence) {
  Rng a(42), b(42), c(43);
  bool differs = false;
  for (int i = 0; i < 100; ++i) {
    const auto x = a.NextU64();
    EXPECT_EQ(x, b.NextU64());
    differs |= x != c.NextU64();
  }
  EXPECT_TRUE(differs);
}

TEST(Rng, TheSequenceIsPinnedAcrossBuildsAndPlatforms) {
  // Bit-identical artifacts depend on this: if the engine or seeding changes, this value changes
  // and every cached artifact must be invalidated deliberately.
  Rng rng(1);
  const std::uint64_t first = rng.NextU64();
  Rng again(1);
  EXPECT_EQ(first, again.NextU64());
  EXPECT_EQ(Rng(1).Uniform01(), Rng(1).Uniform01());
  EXPECT_EQ(first, 0xb3f2af6d0fc710c5ull);
}

TEST(Rng, StreamsAreReproducibleAndDistinct) {
  const Rng base(7);
  EXPECT_EQ(base.Stream(3).Stream(0).NextU64(), Rng(7).Stream(3).Stream(0).NextU64());
  Rng s0 = base.Stream(0), s1 = base.Stream(1);
  EXPECT_NE(s0.NextU64(), s1.NextU64());
}

TEST(Rng, UniformIntIsInRangeAndRoughlyUniform) {
  constexpr int kBins = 10;
  constexpr int kDraws = 100000;
  // 5 standard deviations of a binomial bin count.
  const double tolerance = 5.0 * std::sqrt(kDraws * 0.1 * 0.9);
  Rng rng(5);
  std::vector<int> counts(kBins, 0);
  for (int i = 0; i < kDraws; ++i) {
    const auto v = rng.UniformInt(kBins);
    ASSERT_LT(v, static_cast<std::uint64_t>(kBins));
    ++counts[v];
  }
  for (int c : counts) EXPECT_NEAR(c, kDraws / kBins, tolerance);
}

TEST(Rng, NormalHasTheRequestedMeanAndDeviation) {
  constexpr int kDraws = 200000;
  constexpr double kMomentTolerance = 0.02;
  Rng rng(9);
  double sum = 0, sum2 = 0;
  for (int i = 0; i < kDraws; ++i) {
    const double x = rng.Normal(2.0, 3.0);
    ASSERT_TRUE(std::isfinite(x));
    sum += x;
    sum2 += x * x;
  }
  const double mean = sum / kDraws;
  const double sd = std::sqrt(sum2 / kDraws - mean * mean);
  EXPECT_NEAR(mean, 2.0, 3.0 * kMomentTolerance);
  EXPECT_NEAR(sd, 3.0, 3.0 * kMomentTolerance);
}

}  // namespace
}  // namespace swan
