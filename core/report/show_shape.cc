#include "core/report/show_shape.h"

#include <tbb/parallel_for.h>

#include <algorithm>
#include <array>
#include <cstdint>
#include <limits>

#include "core/common/kd_tree.h"

namespace swan::report {
namespace {

// Nearest-neighbour distance of every point.
std::vector<double> NearestDistances(const std::vector<Eigen::Vector3d>& points) {
  std::vector<double> out;
  if (points.size() < 2) return out;
  PointCloud<3> cloud{&points};
  const KdTree<3> tree(3, cloud, nanoflann::KDTreeSingleIndexAdaptorParams(16));
  out.resize(points.size());
  for (std::size_t i = 0; i < points.size(); ++i) {
    std::array<std::size_t, 2> index{};
    std::array<double, 2> dist_sq{};
    tree.knnSearch(points[i].data(), 2, index.data(), dist_sq.data());
    const std::size_t other = index[0] == i ? index[1] : index[0];
    out[i] = (points[i] - points[other]).norm();
  }
  return out;
}

}  // namespace

ShowShape MeasureShowShape(const std::vector<Eigen::Matrix3Xd>& positions, double dt_s,
                           double airborne_z_m) {
  ShowShape shape;
  shape.samples = static_cast<int>(positions.size());
  shape.min_distance_m = std::numeric_limits<double>::infinity();
  if (positions.empty()) return shape;
  shape.fleet = static_cast<int>(positions.front().cols());
  std::vector<int> airborne(positions.size(), 0);
  std::vector<double> closest(positions.size(), std::numeric_limits<double>::infinity());
  std::vector<double> median(positions.size(), 0.0);
  tbb::parallel_for(std::size_t{0}, positions.size(), [&](std::size_t k) {
    std::vector<Eigen::Vector3d> up;
    for (Eigen::Index d = 0; d < positions[k].cols(); ++d) {
      if (positions[k](2, d) > airborne_z_m) up.push_back(positions[k].col(d));
    }
    airborne[k] = static_cast<int>(up.size());
    std::vector<double> nn = NearestDistances(up);
    if (nn.empty()) return;
    closest[k] = *std::min_element(nn.begin(), nn.end());
    const auto mid = nn.begin() + static_cast<std::ptrdiff_t>(nn.size() / 2);
    std::nth_element(nn.begin(), mid, nn.end());
    median[k] = *mid;
  });
  // The first sample with the most drones airborne.
  const auto peak = static_cast<std::size_t>(std::max_element(airborne.begin(), airborne.end()) -
                                             airborne.begin());
  shape.peak_time_s = static_cast<double>(peak) * dt_s;
  shape.airborne_at_peak = airborne[peak];
  shape.fleet_at_peak =
      shape.fleet > 0 ? static_cast<double>(shape.airborne_at_peak) / shape.fleet : 0.0;
  shape.median_nn_at_peak_m = median[peak];
  const auto low =
      static_cast<std::size_t>(std::min_element(closest.begin(), closest.end()) - closest.begin());
  shape.min_distance_m = closest[low];
  shape.min_distance_time_s = static_cast<double>(low) * dt_s;
  shape.spacing_ratio =
      shape.min_distance_m > 0.0 && shape.min_distance_m < std::numeric_limits<double>::infinity()
          ? shape.median_nn_at_peak_m / shape.min_distance_m
          : 0.0;
  return shape;
}

}  // namespace swan::report
