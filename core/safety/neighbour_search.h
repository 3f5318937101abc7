// Neighbour sets J of eq. 16h from predicted trajectories, in O(n K log(n K)) with a uniform grid
// over time chunks of the horizon (never the n x n x K distance tensor of AxSwarm).
//
// Two drones are neighbours when their time-aligned predictions come within `activation` of each
// other in envelope-normalised distance, min_k |diag(1/e) (p_i,k - p_j,k)| < activation. Each
// drone keeps its `max_neighbours` closest (ties broken by index); with `symmetric` the sets are
// then made symmetric (a pair kept by either drone is in both sets, so a set may exceed
// max_neighbours). The result is a pure function of the predictions: independent of thread count
// and order.
#pragma once

#include <Eigen/Core>
#include <span>
#include <vector>

namespace swan::safety {

struct NeighbourSearchSettings {
  Eigen::Vector3d envelope_m = Eigen::Vector3d::Constant(0.3);
  double activation = 1.25;
  int max_neighbours = 10;
  int chunk_steps = 10;
  bool symmetric = false;
};

struct NeighbourSets {
  // Drone d's neighbours are indices[offsets[d] .. offsets[d + 1]), closest first, with their
  // normalised minimum distances in distances.
  std::vector<int> offsets;
  std::vector<int> indices;
  std::vector<double> distances;
  // Every pair closer than the activation (before the max_neighbours cut), i < j.
  long long pair_count = 0;
};

// predictions: drone-major, `points` positions per drone (n = predictions.size() / points).
NeighbourSets FindNeighbours(std::span<const Eigen::Vector3d> predictions, int points,
                             const NeighbourSearchSettings& settings);

}  // namespace swan::safety
