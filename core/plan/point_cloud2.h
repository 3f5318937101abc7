// A nanoflann KD-tree over 2-D points (pixels or metres), shared by the planner's neighbour
// queries (the spacing statistic, glitch detection, close-pair separation).
#pragma once

#include <Eigen/Core>
#include <cstddef>
#include <nanoflann.hpp>
#include <vector>

namespace swan::plan {

struct Cloud2 {
  const std::vector<Eigen::Vector2d>* points = nullptr;
  [[nodiscard]] std::size_t kdtree_get_point_count() const { return points->size(); }
  [[nodiscard]] double kdtree_get_pt(std::size_t i, std::size_t dim) const {
    return (*points)[i][static_cast<Eigen::Index>(dim)];
  }
  template <class Box>
  bool kdtree_get_bbox(Box& /*box*/) const {
    return false;
  }
};

using KdTree2 = nanoflann::KDTreeSingleIndexAdaptor<nanoflann::L2_Simple_Adaptor<double, Cloud2>,
                                                    Cloud2, 2, std::size_t>;

}  // namespace swan::plan
