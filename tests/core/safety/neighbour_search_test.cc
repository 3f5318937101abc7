#include "core/safety/neighbour_search.h"

#include <gtest/gtest.h>

#include <cmath>
#include <limits>
#include <random>
#include <vector>

namespace swan::safety {
namespace {

// min_k |diag(1/e) (p_i,k - p_j,k)| by brute force.
double BruteDistance(const std::vector<Eigen::Vector3d>& p, int points, int i, int j,
                     const Eigen::Vector3d& e) {
  double best = std::numeric_limits<double>::infinity();
  for (int k = 0; k < points; ++k) {
    best = std::min(best, (p[static_cast<std::size_t>(i * points + k)] -
                           p[static_cast<std::size_t>(j * points + k)])
                              .cwiseQuotient(e)
                              .norm());
  }
  return best;
}

TEST(NeighbourSearchTest, FindsExactlyThePairsBruteForceFindsEvenWhenAPredictionRunsFarOff) {
  constexpr int kDrones = 60;
  constexpr int kPoints = 51;
  NeighbourSearchSettings settings;
  settings.envelope_m = Eigen::Vector3d(0.3, 0.3, 0.6);
  settings.activation = 1.6;
  settings.max_neighbours = 100;
  std::mt19937 rng(7);
  std::uniform_real_distribution<double> u(-1.5, 1.5);
  std::vector<Eigen::Vector3d> p(kDrones * kPoints);
  for (int d = 0; d < kDrones; ++d) {
    const Eigen::Vector3d start(u(rng), u(rng), 3.0 + u(rng));
    const Eigen::Vector3d vel(u(rng), u(rng), 0.2 * u(rng));
    for (int k = 0; k < kPoints; ++k) p[d * kPoints + k] = start + 0.125 * k * vel;
  }
  // Drone 0's tail diverges (an extrapolated plan): 10 km within the last chunk. Its box alone
  // would cover ~10^8 grid cells.
  for (int k = 45; k < kPoints; ++k) {
    p[k] = p[44] + Eigen::Vector3d(1e4 * (k - 44), -3e3 * (k - 44), 0.0);
  }
  const NeighbourSets sets = FindNeighbours(p, kPoints, settings);
  long long pairs = 0;
  for (int i = 0; i < kDrones; ++i) {
    for (int j = i + 1; j < kDrones; ++j) {
      const double truth = BruteDistance(p, kPoints, i, j, settings.envelope_m);
      bool found = false;
      for (int m = sets.offsets[i]; m < sets.offsets[i + 1]; ++m) {
        if (sets.indices[static_cast<std::size_t>(m)] != j) continue;
        found = true;
        EXPECT_NEAR(sets.distances[static_cast<std::size_t>(m)], truth, 1e-12);
      }
      EXPECT_EQ(found, truth < settings.activation) << i << " " << j << " at " << truth;
      if (truth < settings.activation) ++pairs;
    }
  }
  EXPECT_EQ(sets.pair_count, pairs);
  EXPECT_GT(pairs, 0);
}

TEST(NeighbourSearchTest, SymmetricSetsHoldEveryPairInBothDronesSets) {
  constexpr int kDrones = 30;
  constexpr int kPoints = 11;
  NeighbourSearchSettings settings;
  settings.activation = 1.6;
  settings.max_neighbours = 2;
  settings.symmetric = true;
  std::vector<Eigen::Vector3d> p(kDrones * kPoints);
  // A tight cluster: everybody is within the activation of everybody, so the cap binds.
  for (int d = 0; d < kDrones; ++d) {
    for (int k = 0; k < kPoints; ++k) {
      p[d * kPoints + k] = Eigen::Vector3d(0.01 * d, 0.02 * (d % 3), 3.0 + 0.001 * k);
    }
  }
  const NeighbourSets sets = FindNeighbours(p, kPoints, settings);
  auto has = [&](int a, int b) {
    for (int m = sets.offsets[a]; m < sets.offsets[a + 1]; ++m) {
      if (sets.indices[static_cast<std::size_t>(m)] == b) return true;
    }
    return false;
  };
  for (int a = 0; a < kDrones; ++a) {
    EXPECT_GE(sets.offsets[a + 1] - sets.offsets[a], 2);
    for (int m = sets.offsets[a]; m < sets.offsets[a + 1]; ++m) {
      EXPECT_TRUE(has(sets.indices[static_cast<std::size_t>(m)], a));
    }
  }
}

}  // namespace
}  // namespace swan::safety
