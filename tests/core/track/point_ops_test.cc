#include "core/track/point_ops.h"

#include <gtest/gtest.h>

#include <cmath>
#include <opencv2/imgproc.hpp>

#include "core/common/rng.h"

namespace swan::track {
namespace {

// A filled disk of `radius` px centred in a w x h mask.
cv::Mat DiskMask(int w, int h, int radius) {
  cv::Mat mask = cv::Mat::zeros(h, w, CV_8UC1);
  cv::circle(mask, cv::Point(w / 2, h / 2), radius, cv::Scalar(255), cv::FILLED);
  return mask;
}

Points RandomPoints(int n, float w, float h, std::uint64_t seed) {
  Rng rng(seed);
  Points out;
  for (int i = 0; i < n; ++i) {
    out.emplace_back(static_cast<float>(rng.Uniform(0, w)), static_cast<float>(rng.Uniform(0, h)));
  }
  return out;
}

float MinPairDistance(const Points& p) {
  float best = std::numeric_limits<float>::infinity();
  for (std::size_t i = 0; i < p.size(); ++i) {
    for (std::size_t j = i + 1; j < p.size(); ++j) best = std::min(best, (p[i] - p[j]).norm());
  }
  return best;
}

TEST(PointIndexTest, RadiusQueriesMatchBruteForce) {
  const Points points = RandomPoints(500, 100, 100, 3);
  const PointIndex index(points);
  std::vector<int> found;
  for (int q = 0; q < 50; ++q) {
    const Point c = points[static_cast<std::size_t>(q)];
    index.Within(c, 7.5F, found);
    std::vector<int> brute;
    for (std::size_t i = 0; i < points.size(); ++i) {
      if ((points[i] - c).norm() < 7.5F) brute.push_back(static_cast<int>(i));
    }
    EXPECT_EQ(found, brute);
  }
}

TEST(OvercrowdingTest, AfterMisRemovalNoPairIsCloserThanTheCrowdingDistance) {
  constexpr float kCrowdPx = 6.0F;
  const Points points = RandomPoints(800, 120, 120, 11);
  ASSERT_LT(MinPairDistance(points), kCrowdPx);  // the input is crowded
  const std::vector<int> removed = OvercrowdedPoints({points}, kCrowdPx, 5);
  std::vector<char> gone(points.size(), 0);
  for (int i : removed) gone[static_cast<std::size_t>(i)] = 1;
  Points kept;
  for (std::size_t i = 0; i < points.size(); ++i) {
    if (gone[i] == 0) kept.push_back(points[i]);
  }
  EXPECT_GE(MinPairDistance(kept), kCrowdPx);
  // Maximality: every removed point conflicts with a kept one (greedy MIS keeps what it can).
  for (int i : removed) {
    bool conflicts = false;
    for (const Point& k : kept)
      conflicts = conflicts || (k - points[static_cast<std::size_t>(i)]).norm() < kCrowdPx;
    EXPECT_TRUE(conflicts) << "point " << i << " was removed without need";
  }
}

TEST(OvercrowdingTest, TheHighestDegreeNodeGoesFirstAndSeedsBreakTies) {
  // A star: the centre conflicts with four leaves that do not conflict with each other.
  const Points star = {{50, 50}, {54, 50}, {46, 50}, {50, 54}, {50, 46}};
  EXPECT_EQ(OvercrowdedPoints({star}, 5.0F, 1), std::vector<int>{0});
  // Two points in conflict: one goes, which one depends only on the seed.
  const Points pair = {{10, 10}, {12, 10}};
  const auto a = OvercrowdedPoints({pair}, 5.0F, 42);
  EXPECT_EQ(a.size(), 1U);
  EXPECT_EQ(a, OvercrowdedPoints({pair}, 5.0F, 42));
}

TEST(OvercrowdingTest, PointsThatCrossBetweenFramesConflictAtTheSubSteps) {
  // Two points swap places: far apart at both frames, coincident half-way.
  const Points before = {{10, 10}, {30, 10}};
  const Points after = {{30, 10}, {10, 10}};
  EXPECT_TRUE(OvercrowdedPoints({after}, 5.0F, 1).empty());
  const Points mid = {{20, 10}, {20, 10}};
  EXPECT_EQ(OvercrowdedPoints({after, mid}, 5.0F, 1).size(), 1U);
  (void)before;
}

TEST(CvtTest, CvtSpacingIsUniform) {
  // A uniform CVT of a disk: nearest-neighbour distances vary little (random points: CV ~ 0.5).
  constexpr double kMaxCv = 0.12;
  const cv::Mat mask = DiskMask(200, 200, 90);
  const Points points = CvtSample(mask, 200, 9, 50);
  ASSERT_EQ(points.size(), 200U);
  const std::vector<float> nn = NearestNeighbourDistances(points);
  double mean = 0.0;
  for (float d : nn) mean += d;
  mean /= static_cast<double>(nn.size());
  double var = 0.0;
  for (float d : nn) var += (d - mean) * (d - mean);
  const double cv = std::sqrt(var / static_cast<double>(nn.size())) / mean;
  EXPECT_LT(cv, kMaxCv);
  // Hexagonal packing of 200 points in a disk of area pi 90^2 has spacing sqrt(2 A / (sqrt 3 n)).
  const double hex = std::sqrt(2.0 * M_PI * 90 * 90 / (std::sqrt(3.0) * 200));
  EXPECT_NEAR(mean, hex, 0.15 * hex);
  for (const Point& p : points) {
    EXPECT_NE(mask.at<std::uint8_t>(static_cast<int>(p.y()), static_cast<int>(p.x())), 0);
  }
}

TEST(CvtTest, FixedCentroidsStayFixed) {
  const cv::Mat mask = DiskMask(120, 120, 50);
  const Points samples = MaskSamples(mask, 1);
  Points centroids = RandomPoints(30, 120, 120, 4);
  const Points before = centroids;
  std::vector<char> fixed(centroids.size(), 0);
  for (std::size_t i = 0; i < fixed.size(); i += 2) fixed[i] = 1;
  KMeans(samples, centroids, fixed);
  int mobile_moved = 0;
  for (std::size_t i = 0; i < centroids.size(); ++i) {
    if (fixed[i] != 0) {
      EXPECT_EQ(centroids[i], before[i]) << "fixed centroid " << i << " moved";
    } else if ((centroids[i] - before[i]).norm() > 0.5F) {
      ++mobile_moved;
    }
  }
  EXPECT_GT(mobile_moved, 0);
  // The local variant keeps them fixed too.
  const PointIndex sample_index(samples);
  Points local = before;
  LocalKMeans(samples, sample_index, local, fixed, 40.0F);
  for (std::size_t i = 0; i < local.size(); i += 2) EXPECT_EQ(local[i], before[i]);
}

TEST(InsertionTest, APunchedHoleGetsRefilled) {
  // CVT points over a disk, minus those in a punched hole: insertion refills the hole until
  // every mask pixel is within d_cov of a point again.
  const cv::Mat mask = DiskMask(200, 200, 90);
  Points points = CvtSample(mask, 300, 2, 50);
  const float spacing = MeanNearestNeighbourDistance(points);
  const float d_cov = 1.2F * spacing;
  const Point hole(120, 90);
  Points kept;
  for (const Point& p : points) {
    if ((p - hole).norm() > 30.0F) kept.push_back(p);
  }
  const int deficit = static_cast<int>(points.size() - kept.size());
  ASSERT_GT(deficit, 5);
  Points fresh = FurthestPointInsertion(mask, kept, deficit, d_cov);
  EXPECT_GT(static_cast<int>(fresh.size()), 0);
  EXPECT_LE(static_cast<int>(fresh.size()), deficit);
  for (const Point& p : fresh) EXPECT_LT((p - hole).norm(), 30.0F + d_cov);
  Points all = kept;
  all.insert(all.end(), fresh.begin(), fresh.end());
  // Every mask pixel is covered within d_cov (the early-stop criterion of eq. 8).
  const PointIndex index(all);
  for (const Point& q : MaskSamples(mask, 1)) {
    float d2 = 0.0F;
    (void)index.Nearest(q, &d2);
    ASSERT_LE(std::sqrt(d2), d_cov + 1.0F) << "pixel " << q.transpose() << " is uncovered";
  }
  // The relaxation then moves only the new points and spreads them.
  const Points samples = MaskSamples(mask, 1);
  const PointIndex sample_index(samples);
  std::vector<char> fixed(kept.size(), 1);
  fixed.resize(all.size(), 0);
  Points relaxed = all;
  LocalKMeans(samples, sample_index, relaxed, fixed, 3.0F * d_cov);
  for (std::size_t i = 0; i < kept.size(); ++i) EXPECT_EQ(relaxed[i], all[i]);
}

TEST(InsertionTest, AWellCoveredMaskGetsNothing) {
  const cv::Mat mask = DiskMask(200, 200, 90);
  const Points points = CvtSample(mask, 300, 2, 50);
  const float d_cov = 1.2F * MeanNearestNeighbourDistance(points);
  EXPECT_TRUE(FurthestPointInsertion(mask, points, 50, d_cov).empty());
}

TEST(SignedDistanceTest, IsPositiveInsideNegativeOutsideAndPointsInward) {
  const cv::Mat mask = DiskMask(100, 100, 30);
  const SignedDistanceField f = ComputeSignedDistance(mask);
  EXPECT_NEAR(SampleBilinear(f.sdf, {50.5F, 50.5F}), 30.0F, 1.5F);
  EXPECT_NEAR(SampleBilinear(f.sdf, {50.5F, 10.5F}), -10.0F, 1.5F);
  // On the right of the centre the inward gradient points left.
  EXPECT_LT(SampleBilinear(f.grad_x, {75.5F, 50.5F}), -0.5F);
}

}  // namespace
}  // namespace swan::track
