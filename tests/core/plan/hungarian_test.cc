#include "core/plan/hungarian.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <numeric>

#include "core/common/rng.h"

namespace swan::plan {
namespace {

constexpr double kCostTolerance = 1e-9;

TEST(HungarianTest, AssignmentCostEqualsTheBruteForceOptimum) {
  Rng rng(42);
  for (int trial = 0; trial < 30; ++trial) {
    const int rows = 1 + static_cast<int>(rng.UniformInt(5));
    const int cols = rows + static_cast<int>(rng.UniformInt(3));
    std::vector<double> cost(static_cast<std::size_t>(rows * cols));
    for (double& c : cost) c = rng.Uniform(0.0, 10.0);
    const auto assignment = SolveAssignment(cost, rows, cols);
    double got = 0.0;
    std::vector<int> used;
    for (int r = 0; r < rows; ++r) {
      const int c = assignment[static_cast<std::size_t>(r)];
      ASSERT_GE(c, 0);
      used.push_back(c);
      got += cost[static_cast<std::size_t>(r * cols + c)];
    }
    std::sort(used.begin(), used.end());
    EXPECT_TRUE(std::adjacent_find(used.begin(), used.end()) == used.end());
    std::vector<int> perm(static_cast<std::size_t>(cols));
    std::iota(perm.begin(), perm.end(), 0);
    double best = 1e300;
    do {
      double s = 0.0;
      for (int r = 0; r < rows; ++r)
        s += cost[static_cast<std::size_t>(r * cols + perm[static_cast<std::size_t>(r)])];
      best = std::min(best, s);
    } while (std::next_permutation(perm.begin(), perm.end()));
    EXPECT_NEAR(got, best, kCostTolerance) << "trial " << trial;
  }
}

}  // namespace
}  // namespace swan::plan
