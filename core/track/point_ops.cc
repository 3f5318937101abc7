#include "core/track/point_ops.h"

#include <tbb/blocked_range.h>
#include <tbb/parallel_for.h>

#include <algorithm>
#include <cmath>
#include <limits>
#include <nanoflann.hpp>
#include <opencv2/imgproc.hpp>
#include <set>
#include <tuple>
#include <utility>

#include "core/common/rng.h"

namespace swan::track {
namespace {

// nanoflann's dataset interface over a Points vector.
struct PointsAdaptor {
  const Points* points;
  [[nodiscard]] std::size_t kdtree_get_point_count() const { return points->size(); }
  [[nodiscard]] float kdtree_get_pt(std::size_t i, std::size_t dim) const {
    return (*points)[i][static_cast<int>(dim)];
  }
  template <class BBox>
  bool kdtree_get_bbox(BBox& /*bbox*/) const {
    return false;
  }
};

using KdTree =
    nanoflann::KDTreeSingleIndexAdaptor<nanoflann::L2_Simple_Adaptor<float, PointsAdaptor>,
                                        PointsAdaptor, 2, std::uint32_t>;

// Leaf size 10 is nanoflann's recommended compromise between build and query time for 2-D data.
constexpr std::size_t kLeafSize = 10;
constexpr float kFarDistance = 1e6F;

}  // namespace

struct PointIndex::Tree {
  explicit Tree(const Points* points)
      : adaptor{points}, tree(2, adaptor, nanoflann::KDTreeSingleIndexAdaptorParams(kLeafSize)) {}
  PointsAdaptor adaptor;
  KdTree tree;
};

PointIndex::PointIndex(Points points) : points_(std::move(points)) {
  if (!points_.empty()) tree_ = std::make_unique<Tree>(&points_);
}

PointIndex::~PointIndex() = default;

void PointIndex::Within(const Point& query, float radius_px, std::vector<int>& out) const {
  out.clear();
  if (!tree_) return;
  std::vector<std::pair<std::uint32_t, float>> found;
  const float q[2] = {query.x(), query.y()};
  tree_->tree.radiusSearch(q, radius_px * radius_px, found, nanoflann::SearchParams(32, 0, false));
  out.reserve(found.size());
  for (const auto& [index, dist_sq] : found) out.push_back(static_cast<int>(index));
  std::sort(out.begin(), out.end());
}

int PointIndex::Nearest(const Point& query, float* dist_sq) const {
  if (!tree_) return -1;
  std::uint32_t index = 0;
  float d = 0.0F;
  const float q[2] = {query.x(), query.y()};
  tree_->tree.knnSearch(q, 1, &index, &d);
  if (dist_sq != nullptr) *dist_sq = d;
  return static_cast<int>(index);
}

float PointIndex::NearestOtherDistance(int i) const {
  if (!tree_ || points_.size() < 2) return std::numeric_limits<float>::infinity();
  std::uint32_t index[2] = {0, 0};
  float d[2] = {0.0F, 0.0F};
  const Point& p = points_[static_cast<std::size_t>(i)];
  const float q[2] = {p.x(), p.y()};
  const std::size_t n = tree_->tree.knnSearch(q, 2, index, d);
  // The query point itself is one of the two results (distance 0); the other is its neighbour.
  // With duplicates both may be at distance 0, which is the right answer then.
  if (n < 2) return std::numeric_limits<float>::infinity();
  const float other = static_cast<int>(index[0]) == i ? d[1] : d[0];
  return std::sqrt(other);
}

std::vector<float> NearestNeighbourDistances(const Points& points) {
  std::vector<float> out(points.size(), std::numeric_limits<float>::infinity());
  if (points.size() < 2) return out;
  const PointIndex index(points);
  tbb::parallel_for(tbb::blocked_range<std::size_t>(0, points.size()),
                    [&](const tbb::blocked_range<std::size_t>& r) {
                      for (std::size_t i = r.begin(); i != r.end(); ++i) {
                        out[i] = index.NearestOtherDistance(static_cast<int>(i));
                      }
                    });
  return out;
}

float MeanNearestNeighbourDistance(const Points& points) {
  if (points.size() < 2) return 0.0F;
  double sum = 0.0;
  for (float d : NearestNeighbourDistances(points)) sum += d;
  return static_cast<float>(sum / static_cast<double>(points.size()));
}

SignedDistanceField ComputeSignedDistance(const cv::Mat& mask) {
  SignedDistanceField field;
  const int inside = cv::countNonZero(mask);
  if (inside == 0 || inside == mask.rows * mask.cols) {
    field.sdf =
        cv::Mat(mask.size(), CV_32FC1, cv::Scalar(inside == 0 ? -kFarDistance : kFarDistance));
    field.grad_x = cv::Mat::zeros(mask.size(), CV_32FC1);
    field.grad_y = cv::Mat::zeros(mask.size(), CV_32FC1);
    return field;
  }
  cv::Mat binary;
  cv::compare(mask, 0, binary, cv::CMP_GT);
  cv::Mat outside_binary;
  cv::bitwise_not(binary, outside_binary);
  cv::Mat dist_in;
  cv::Mat dist_out;
  // distanceTransform gives each non-zero pixel its distance to the nearest zero pixel centre.
  cv::distanceTransform(binary, dist_in, cv::DIST_L2, cv::DIST_MASK_PRECISE, CV_32F);
  cv::distanceTransform(outside_binary, dist_out, cv::DIST_L2, cv::DIST_MASK_PRECISE, CV_32F);
  field.sdf = dist_in - dist_out;
  // Central differences ([-1 0 1] / 2), no smoothing: the SDF is already smooth where it matters.
  cv::Sobel(field.sdf, field.grad_x, CV_32F, 1, 0, 1, 0.5, 0.0, cv::BORDER_REPLICATE);
  cv::Sobel(field.sdf, field.grad_y, CV_32F, 0, 1, 1, 0.5, 0.0, cv::BORDER_REPLICATE);
  return field;
}

float SampleBilinear(const cv::Mat& image, const Point& p) {
  const float x = std::clamp(p.x() - 0.5F, 0.0F, static_cast<float>(image.cols - 1));
  const float y = std::clamp(p.y() - 0.5F, 0.0F, static_cast<float>(image.rows - 1));
  const int x0 = std::min(static_cast<int>(x), image.cols - 1);
  const int y0 = std::min(static_cast<int>(y), image.rows - 1);
  const int x1 = std::min(x0 + 1, image.cols - 1);
  const int y1 = std::min(y0 + 1, image.rows - 1);
  const float fx = x - static_cast<float>(x0);
  const float fy = y - static_cast<float>(y0);
  const float* r0 = image.ptr<float>(y0);
  const float* r1 = image.ptr<float>(y1);
  const float top = r0[x0] + fx * (r0[x1] - r0[x0]);
  const float bottom = r1[x0] + fx * (r1[x1] - r1[x0]);
  return top + fy * (bottom - top);
}

Point SampleBilinear2(const cv::Mat& image, const Point& p) {
  const float x = std::clamp(p.x() - 0.5F, 0.0F, static_cast<float>(image.cols - 1));
  const float y = std::clamp(p.y() - 0.5F, 0.0F, static_cast<float>(image.rows - 1));
  const int x0 = std::min(static_cast<int>(x), image.cols - 1);
  const int y0 = std::min(static_cast<int>(y), image.rows - 1);
  const int x1 = std::min(x0 + 1, image.cols - 1);
  const int y1 = std::min(y0 + 1, image.rows - 1);
  const float fx = x - static_cast<float>(x0);
  const float fy = y - static_cast<float>(y0);
  const auto* r0 = image.ptr<cv::Vec2f>(y0);
  const auto* r1 = image.ptr<cv::Vec2f>(y1);
  const cv::Vec2f top = r0[x0] + fx * (r0[x1] - r0[x0]);
  const cv::Vec2f bottom = r1[x0] + fx * (r1[x1] - r1[x0]);
  const cv::Vec2f v = top + fy * (bottom - top);
  return {v[0], v[1]};
}

Points MaskSamples(const cv::Mat& mask, int stride) {
  stride = std::max(1, stride);
  Points out;
  for (int r = stride / 2; r < mask.rows; r += stride) {
    const auto* row = mask.ptr<std::uint8_t>(r);
    for (int c = stride / 2; c < mask.cols; c += stride) {
      if (row[c] != 0) {
        out.emplace_back(static_cast<float>(c) + 0.5F, static_cast<float>(r) + 0.5F);
      }
    }
  }
  return out;
}

int SampleStride(int area, int points, int samples_per_point) {
  if (samples_per_point <= 0 || points <= 0 || area <= 0) return 1;
  const double wanted = static_cast<double>(points) * samples_per_point;
  return std::max(1, static_cast<int>(std::floor(std::sqrt(area / wanted))));
}

int KMeans(const Points& samples, Points& centroids, const std::vector<char>& fixed,
           const KMeansOptions& options) {
  if (centroids.empty() || samples.empty()) return 0;
  std::vector<int> owner(samples.size(), -1);
  int iteration = 0;
  for (; iteration < options.max_iterations; ++iteration) {
    const PointIndex index(centroids);
    tbb::parallel_for(tbb::blocked_range<std::size_t>(0, samples.size()),
                      [&](const tbb::blocked_range<std::size_t>& r) {
                        for (std::size_t i = r.begin(); i != r.end(); ++i) {
                          owner[i] = index.Nearest(samples[i]);
                        }
                      });
    // Sequential accumulation in sample order keeps the sums independent of the thread count.
    std::vector<Eigen::Vector2d> sum(centroids.size(), Eigen::Vector2d::Zero());
    std::vector<int> count(centroids.size(), 0);
    for (std::size_t i = 0; i < samples.size(); ++i) {
      const auto k = static_cast<std::size_t>(owner[i]);
      sum[k] += samples[i].cast<double>();
      ++count[k];
    }
    float moved = 0.0F;
    for (std::size_t k = 0; k < centroids.size(); ++k) {
      if ((!fixed.empty() && fixed[k] != 0) || count[k] == 0) continue;
      const Point next = (sum[k] / count[k]).cast<float>();
      moved = std::max(moved, (next - centroids[k]).norm());
      centroids[k] = next;
    }
    if (moved <= options.tolerance_px) {
      ++iteration;
      break;
    }
  }
  return iteration;
}

int LocalKMeans(const Points& samples, const PointIndex& sample_index, Points& centroids,
                const std::vector<char>& fixed, float radius_px, const KMeansOptions& options) {
  std::vector<std::size_t> mobile;
  for (std::size_t k = 0; k < centroids.size(); ++k) {
    if (fixed.empty() || fixed[k] == 0) mobile.push_back(k);
  }
  if (mobile.empty() || samples.empty()) return 0;
  int iteration = 0;
  std::vector<Point> next(mobile.size());
  std::vector<float> moved(mobile.size());
  for (; iteration < options.max_iterations; ++iteration) {
    const PointIndex index(centroids);
    tbb::parallel_for(tbb::blocked_range<std::size_t>(0, mobile.size()),
                      [&](const tbb::blocked_range<std::size_t>& r) {
                        std::vector<int> near;
                        for (std::size_t m = r.begin(); m != r.end(); ++m) {
                          const std::size_t k = mobile[m];
                          sample_index.Within(centroids[k], radius_px, near);
                          Eigen::Vector2d sum = Eigen::Vector2d::Zero();
                          int count = 0;
                          for (int s : near) {
                            const Point& p = samples[static_cast<std::size_t>(s)];
                            if (static_cast<std::size_t>(index.Nearest(p)) != k) continue;
                            sum += p.cast<double>();
                            ++count;
                          }
                          next[m] = count > 0 ? Point((sum / count).cast<float>()) : centroids[k];
                          moved[m] = (next[m] - centroids[k]).norm();
                        }
                      });
    float max_moved = 0.0F;
    for (std::size_t m = 0; m < mobile.size(); ++m) {
      centroids[mobile[m]] = next[m];
      max_moved = std::max(max_moved, moved[m]);
    }
    if (max_moved <= options.tolerance_px) {
      ++iteration;
      break;
    }
  }
  return iteration;
}

Points FurthestPointSeeds(const Points& samples, int count, int first) {
  Points out;
  if (samples.empty() || count <= 0) return out;
  count = std::min<int>(count, static_cast<int>(samples.size()));
  out.reserve(static_cast<std::size_t>(count));
  std::vector<float> best(samples.size(), std::numeric_limits<float>::infinity());
  std::size_t pick =
      static_cast<std::size_t>(std::clamp(first, 0, static_cast<int>(samples.size()) - 1));
  for (int n = 0; n < count; ++n) {
    const Point chosen = samples[pick];
    out.push_back(chosen);
    float far = -1.0F;
    std::size_t far_index = 0;
    for (std::size_t i = 0; i < samples.size(); ++i) {
      const float d = (samples[i] - chosen).squaredNorm();
      if (d < best[i]) best[i] = d;
      if (best[i] > far) {
        far = best[i];
        far_index = i;
      }
    }
    pick = far_index;
  }
  return out;
}

Points CvtSample(const cv::Mat& mask, int count, std::uint64_t seed, int samples_per_point,
                 const KMeansOptions& options) {
  if (count <= 0) return {};
  const int area = cv::countNonZero(mask);
  if (area == 0) return {};
  Points samples = MaskSamples(mask, SampleStride(area, count, samples_per_point));
  if (static_cast<int>(samples.size()) <= count) {
    // Too few samples on the grid: use every mask pixel, one point per pixel at most.
    samples = MaskSamples(mask, 1);
    if (static_cast<int>(samples.size()) <= count) return samples;
  }
  Rng rng(seed);
  const int first = static_cast<int>(rng.UniformInt(samples.size()));
  Points centroids = FurthestPointSeeds(samples, count, first);
  KMeans(samples, centroids, {}, options);
  return centroids;
}

Points FurthestPointInsertion(const cv::Mat& mask, const Points& existing, int deficit,
                              float d_cov_px) {
  Points picked;
  if (deficit <= 0) return picked;
  cv::Mat seeds(mask.size(), CV_8UC1, cv::Scalar(255));
  for (const Point& p : existing) {
    const int c = static_cast<int>(std::floor(p.x()));
    const int r = static_cast<int>(std::floor(p.y()));
    if (c >= 0 && r >= 0 && c < mask.cols && r < mask.rows) seeds.at<std::uint8_t>(r, c) = 0;
  }
  cv::Mat coverage;
  if (existing.empty()) {
    coverage = cv::Mat(mask.size(), CV_32FC1, cv::Scalar(kFarDistance));
  } else {
    cv::distanceTransform(seeds, coverage, cv::DIST_L2, cv::DIST_MASK_PRECISE, CV_32F);
  }
  // Candidates C_cov of eq. 8, with their squared distance to the nearest point so far.
  Points candidates;
  std::vector<float> best_sq;
  const float d_cov_sq = d_cov_px * d_cov_px;
  for (int r = 0; r < mask.rows; ++r) {
    const auto* m = mask.ptr<std::uint8_t>(r);
    const auto* c = coverage.ptr<float>(r);
    for (int x = 0; x < mask.cols; ++x) {
      if (m[x] != 0 && c[x] > d_cov_px) {
        candidates.emplace_back(static_cast<float>(x) + 0.5F, static_cast<float>(r) + 0.5F);
        best_sq.push_back(c[x] * c[x]);
      }
    }
  }
  while (static_cast<int>(picked.size()) < deficit && !candidates.empty()) {
    std::size_t far_index = 0;
    for (std::size_t i = 1; i < candidates.size(); ++i) {
      if (best_sq[i] > best_sq[far_index]) far_index = i;
    }
    // Early stop: every remaining candidate is within d_cov of a point.
    if (best_sq[far_index] <= d_cov_sq) break;
    const Point chosen = candidates[far_index];
    picked.push_back(chosen);
    for (std::size_t i = 0; i < candidates.size(); ++i) {
      best_sq[i] = std::min(best_sq[i], (candidates[i] - chosen).squaredNorm());
    }
  }
  return picked;
}

std::vector<int> OvercrowdedPoints(const std::vector<Points>& configurations, float d_crowd_px,
                                   std::uint64_t seed) {
  if (configurations.empty()) return {};
  const std::size_t n = configurations.front().size();
  std::vector<std::vector<int>> adjacency(n);
  for (const Points& config : configurations) {
    const PointIndex index(config);
    std::vector<std::vector<int>> found(n);
    tbb::parallel_for(tbb::blocked_range<std::size_t>(0, n),
                      [&](const tbb::blocked_range<std::size_t>& r) {
                        std::vector<int> near;
                        for (std::size_t i = r.begin(); i != r.end(); ++i) {
                          index.Within(config[i], d_crowd_px, near);
                          for (int j : near) {
                            if (static_cast<std::size_t>(j) != i) found[i].push_back(j);
                          }
                        }
                      });
    for (std::size_t i = 0; i < n; ++i) {
      if (found[i].empty()) continue;
      std::vector<int> merged;
      std::set_union(adjacency[i].begin(), adjacency[i].end(), found[i].begin(), found[i].end(),
                     std::back_inserter(merged));
      adjacency[i] = std::move(merged);
    }
  }
  // Random tie-break priorities, drawn in index order from the seed.
  Rng rng(seed);
  std::vector<std::uint64_t> priority(n);
  for (auto& p : priority) p = rng.NextU64();
  std::vector<int> degree(n);
  std::set<std::tuple<int, std::uint64_t, int>> queue;
  for (std::size_t i = 0; i < n; ++i) {
    degree[i] = static_cast<int>(adjacency[i].size());
    if (degree[i] > 0) queue.emplace(degree[i], priority[i], static_cast<int>(i));
  }
  std::vector<char> removed(n, 0);
  std::vector<int> out;
  while (!queue.empty()) {
    const auto top = std::prev(queue.end());
    const int i = std::get<2>(*top);
    queue.erase(top);
    removed[static_cast<std::size_t>(i)] = 1;
    out.push_back(i);
    for (int j : adjacency[static_cast<std::size_t>(i)]) {
      const auto uj = static_cast<std::size_t>(j);
      if (removed[uj] != 0) continue;
      queue.erase({degree[uj], priority[uj], j});
      --degree[uj];
      if (degree[uj] > 0) queue.emplace(degree[uj], priority[uj], j);
    }
  }
  // The greedy removal can take a node whose neighbours all went later; putting such nodes back
  // (latest removal first) keeps the set independent and makes it maximal.
  for (auto it = out.rbegin(); it != out.rend(); ++it) {
    const auto ui = static_cast<std::size_t>(*it);
    bool free = true;
    for (int j : adjacency[ui]) free = free && removed[static_cast<std::size_t>(j)] != 0;
    if (free) {
      removed[ui] = 0;
      *it = -1;
    }
  }
  out.erase(std::remove(out.begin(), out.end(), -1), out.end());
  std::sort(out.begin(), out.end());
  return out;
}

}  // namespace swan::track
