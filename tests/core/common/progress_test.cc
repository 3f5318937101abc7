#include "core/common/progress.h"

#include <gtest/gtest.h>

#include <vector>

namespace swan {
namespace {

constexpr double kTolerance = 1e-12;

TEST(Progress, SubScopesMapTheirFractionIntoTheParentRange) {
  std::vector<double> seen;
  const Progress root([&](double f, std::string_view) { seen.push_back(f); }, CancelToken());
  const Progress second_half = root.Sub(0.5, 1.0);
  const Progress quarter = second_half.Sub(0.5, 1.0);
  second_half.Report(0.0);
  second_half.Report(0.5);
  quarter.Report(1.0);
  quarter.Report(2.0);  // clamped
  ASSERT_EQ(seen.size(), 4u);
  EXPECT_NEAR(seen[0], 0.5, kTolerance);
  EXPECT_NEAR(seen[1], 0.75, kTolerance);
  EXPECT_NEAR(seen[2], 1.0, kTolerance);
  EXPECT_NEAR(seen[3], 1.0, kTolerance);
}

TEST(Progress, CancellationIsSharedByCopiesAndSubScopes) {
  CancelToken token;
  const Progress root([](double, std::string_view) {}, token);
  const Progress sub = root.Sub(0.1, 0.2);
  EXPECT_FALSE(sub.IsCancelled());
  token.Cancel();
  EXPECT_TRUE(root.IsCancelled());
  EXPECT_TRUE(sub.IsCancelled());
}

TEST(Progress, ADefaultProgressIsSilentAndNeverCancelled) {
  const Progress p;
  p.Report(0.5, "nothing listens");
  EXPECT_FALSE(p.IsCancelled());
}

}  // namespace
}  // namespace swan
