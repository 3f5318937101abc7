// The geometric building blocks of the adaptive tracker (Algorithm 1), each usable and tested on
// its own: a KD-tree over 2-D points (nanoflann), the mask's signed distance field, K-means CVT
// with optionally fixed centroids, furthest point sampling into uncovered mask regions (eq. 8),
// and the greedy maximum independent set of the overcrowding graph (eq. 7).
//
// Coordinates are image pixels as in core/model/track_set.h: x right, y down, (0, 0) the top-left
// corner of the top-left pixel, so pixel (column c, row r) has its centre at (c + 0.5, r + 0.5).
// Nothing here does I/O or throws; all functions are deterministic for given inputs (and seed),
// whatever the number of TBB threads.
#pragma once

#include <Eigen/Core>
#include <cstdint>
#include <memory>
#include <opencv2/core/mat.hpp>
#include <vector>

namespace swan::track {

using Point = Eigen::Vector2f;
using Points = std::vector<Point>;

// A static KD-tree over a copy of `points` (nanoflann). Queries are O(log n) on average.
class PointIndex {
 public:
  explicit PointIndex(Points points);
  ~PointIndex();
  PointIndex(const PointIndex&) = delete;
  PointIndex& operator=(const PointIndex&) = delete;

  [[nodiscard]] int Size() const { return static_cast<int>(points_.size()); }
  [[nodiscard]] const Points& Data() const { return points_; }
  // Indices of the points strictly closer than `radius_px` to `query`, in ascending index order
  // (so sums over them do not depend on the tree's traversal order). `out` is overwritten.
  void Within(const Point& query, float radius_px, std::vector<int>& out) const;
  // The index of the nearest point (lowest index among equidistant ones is not guaranteed, but
  // the answer is deterministic); -1 when empty. `dist_sq` receives the squared distance.
  [[nodiscard]] int Nearest(const Point& query, float* dist_sq = nullptr) const;
  // The distance from point `i` to its nearest other point; +inf when alone.
  [[nodiscard]] float NearestOtherDistance(int i) const;

 private:
  struct Tree;
  Points points_;
  std::unique_ptr<Tree> tree_;
};

// Mean nearest-neighbour distance of `points` (the paper's l_rho for a CVT sampling); 0 for
// fewer than two points.
[[nodiscard]] float MeanNearestNeighbourDistance(const Points& points);
// Nearest-neighbour distance of every point (+inf for a single point).
[[nodiscard]] std::vector<float> NearestNeighbourDistances(const Points& points);

// The signed distance field of a binary mask (non-zero = inside), CV_32FC1 in pixels, positive
// inside (distance to the nearest outside pixel centre) and negative outside (minus the distance
// to the nearest inside pixel centre), plus its central-difference gradient (pointing inward).
// The paper's D (eq. 6) is the negative of this. An empty mask gives -1e6 everywhere (so every
// point is an outlier), a full one +1e6.
struct SignedDistanceField {
  cv::Mat sdf;     // CV_32FC1
  cv::Mat grad_x;  // CV_32FC1, d sdf / dx per pixel
  cv::Mat grad_y;  // CV_32FC1
};
[[nodiscard]] SignedDistanceField ComputeSignedDistance(const cv::Mat& mask);

// Bilinear interpolation of a CV_32FC1 image at position `p` (pixel-centre convention), clamped to
// the border.
[[nodiscard]] float SampleBilinear(const cv::Mat& image, const Point& p);
// The same for a CV_32FC2 image.
[[nodiscard]] Point SampleBilinear2(const cv::Mat& image, const Point& p);

// Pixel centres of the mask's non-zero pixels on a regular grid with stride `stride` (>= 1) in
// both directions, row-major. Stride 1 gives every mask pixel.
[[nodiscard]] Points MaskSamples(const cv::Mat& mask, int stride);
// The stride that keeps about `samples_per_point` * `points` samples of a mask of `area` pixels
// (at least 1; 1 when samples_per_point <= 0).
[[nodiscard]] int SampleStride(int area, int points, int samples_per_point);

struct KMeansOptions {
  int max_iterations = 30;
  // Stop when no mobile centroid moved more than this, pixels.
  float tolerance_px = 0.05F;
};

// Lloyd iterations over `samples`: each sample goes to its nearest centroid; centroids i with
// `fixed[i]` stay where they are (the paper's modified K-means of the insertion step), the others
// move to the mean of their samples (a centroid without samples stays). `fixed` empty means none
// is fixed. With samples from a mask this approximates a centroidal Voronoi tessellation. Returns
// the number of iterations run.
int KMeans(const Points& samples, Points& centroids, const std::vector<char>& fixed,
           const KMeansOptions& options = {});

// Like KMeans with fixed centroids, but only the samples within `radius_px` of a mobile centroid
// are assigned (the others cannot change a mobile centroid when its Voronoi cell is smaller than
// that radius); `sample_index` indexes `samples`. Cost grows with the mobile centroids, not with
// the mask.
int LocalKMeans(const Points& samples, const PointIndex& sample_index, Points& centroids,
                const std::vector<char>& fixed, float radius_px, const KMeansOptions& options = {});

// Furthest point sampling seeds: starts at samples[first] and repeatedly adds the sample furthest
// from those chosen; returns `count` points (fewer when there are fewer samples).
[[nodiscard]] Points FurthestPointSeeds(const Points& samples, int count, int first);

// A K-means CVT of `count` points over the mask's pixels: furthest point seeds from a pixel drawn
// with `seed`, then Lloyd iterations over a subsample (stride from SampleStride with
// `samples_per_point`). Empty for an empty mask or count <= 0; at most one point per sample.
[[nodiscard]] Points CvtSample(const cv::Mat& mask, int count, std::uint64_t seed,
                               int samples_per_point, const KMeansOptions& options = {});

// Eq. 8: new points in the mask's low-coverage region. The distance map C is the distance from
// each mask pixel to the nearest of `existing`; candidates are the mask pixels with C > d_cov.
// Furthest point sampling picks first the pixel of largest C, then each time the candidate
// furthest from all existing and picked points, and stops after `deficit` picks or as soon as the
// furthest candidate is closer than `d_cov_px` (the early stop). Returns the picked pixel centres.
[[nodiscard]] Points FurthestPointInsertion(const cv::Mat& mask, const Points& existing,
                                            int deficit, float d_cov_px);

// Eq. 7: the greedy maximum independent set of the conflict graph whose edges join points closer
// than `d_crowd_px`. The union of the edges over all `configurations` (each a position per point,
// e.g. the new frame and interpolated sub-steps) is used, so the survivors keep their distance in
// every configuration. Repeatedly removes the node of highest remaining degree, ties broken by a
// random priority drawn from `seed`, until no edge is left; then removed nodes none of whose
// neighbours survived are put back (latest first), so the kept set is a maximal independent set.
// Returns the removed indices, sorted.
[[nodiscard]] std::vector<int> OvercrowdedPoints(const std::vector<Points>& configurations,
                                                 float d_crowd_px, std::uint64_t seed);

}  // namespace swan::track
