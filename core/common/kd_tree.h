// A nanoflann KD-tree over D-dimensional points held in a std::vector of Eigen vectors: the
// neighbour queries of the planner (spacing statistic, glitch detection, close-pair separation)
// and of the show-shape metrics. O(N log N) to build, O(log N) per query.
#pragma once

#include <Eigen/Core>
#include <cstddef>
#include <nanoflann.hpp>
#include <vector>

namespace swan {

template <int D>
struct PointCloud {
  const std::vector<Eigen::Matrix<double, D, 1>>* points = nullptr;
  [[nodiscard]] std::size_t kdtree_get_point_count() const { return points->size(); }
  [[nodiscard]] double kdtree_get_pt(std::size_t i, std::size_t dim) const {
    return (*points)[i][static_cast<Eigen::Index>(dim)];
  }
  template <class Box>
  bool kdtree_get_bbox(Box& /*box*/) const {
    return false;
  }
};

template <int D>
using KdTree = nanoflann::KDTreeSingleIndexAdaptor<
    nanoflann::L2_Simple_Adaptor<double, PointCloud<D>>, PointCloud<D>, D, std::size_t>;

}  // namespace swan
