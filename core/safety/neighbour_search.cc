#include "core/safety/neighbour_search.h"

#include <tbb/parallel_for.h>
#include <tbb/parallel_sort.h>

#include <algorithm>
#include <cassert>
#include <cmath>
#include <cstdint>
#include <limits>

namespace swan::safety {
namespace {

struct CellEntry {
  std::uint64_t key;
  int drone;
  bool operator<(const CellEntry& o) const { return key != o.key ? key < o.key : drone < o.drone; }
};

// Packs a chunk (7 bits) and a cell (19 bits per coordinate: +-2^18 cells) into one key.
std::uint64_t CellKey(int chunk, std::int64_t x, std::int64_t y, std::int64_t z) {
  constexpr std::int64_t kBias = std::int64_t{1} << 18;
  constexpr std::uint64_t kMask = (std::uint64_t{1} << 19) - 1;
  auto pack = [&](std::int64_t v) { return static_cast<std::uint64_t>(v + kBias) & kMask; };
  return static_cast<std::uint64_t>(chunk) << 57 | pack(x) << 38 | pack(y) << 19 | pack(z);
}

}  // namespace

NeighbourSets FindNeighbours(std::span<const Eigen::Vector3d> predictions, int points,
                             const NeighbourSearchSettings& settings) {
  assert(points > 0 && predictions.size() % static_cast<std::size_t>(points) == 0);
  const int n = static_cast<int>(predictions.size() / static_cast<std::size_t>(points));
  const Eigen::Vector3d inv_e = settings.envelope_m.cwiseInverse();
  const double act = settings.activation;
  const double cell = 2.0 * act;
  const int chunk_steps = std::max({1, settings.chunk_steps, (points + 126) / 127});
  const int chunks = (points + chunk_steps - 1) / chunk_steps;
  auto at = [&](int d, int k) -> const Eigen::Vector3d& {
    return predictions[static_cast<std::size_t>(d) * static_cast<std::size_t>(points) +
                       static_cast<std::size_t>(k)];
  };

  // Broad phase: every drone's box per chunk (normalised coordinates, inflated by half the
  // activation so that boxes of drones closer than it overlap), inserted into each grid cell
  // it covers. A chunk whose box would cover more cells than its points would on their own (a
  // prediction that moves far within the chunk, e.g. a diverging tail) inserts its points'
  // boxes instead: the narrow phase compares time-aligned points, so two points closer than the
  // activation still share a cell, and the work per drone stays bounded by its point count.
  auto insert_box = [&](std::vector<CellEntry>& out, int c, int d, Eigen::Vector3d lo,
                        Eigen::Vector3d hi) {
    lo.array() -= 0.5 * act;
    hi.array() += 0.5 * act;
    const auto x0 = static_cast<std::int64_t>(std::floor(lo.x() / cell));
    const auto x1 = static_cast<std::int64_t>(std::floor(hi.x() / cell));
    const auto y0 = static_cast<std::int64_t>(std::floor(lo.y() / cell));
    const auto y1 = static_cast<std::int64_t>(std::floor(hi.y() / cell));
    const auto z0 = static_cast<std::int64_t>(std::floor(lo.z() / cell));
    const auto z1 = static_cast<std::int64_t>(std::floor(hi.z() / cell));
    for (auto x = x0; x <= x1; ++x) {
      for (auto y = y0; y <= y1; ++y) {
        for (auto z = z0; z <= z1; ++z) out.push_back({CellKey(c, x, y, z), d});
      }
    }
  };
  std::vector<std::vector<CellEntry>> per_drone(static_cast<std::size_t>(n));
  tbb::parallel_for(0, n, [&](int d) {
    auto& out = per_drone[static_cast<std::size_t>(d)];
    for (int c = 0; c < chunks; ++c) {
      const int begin = std::max(0, c * chunk_steps - 1);
      const int end = std::min(points, (c + 1) * chunk_steps);
      Eigen::Vector3d lo = Eigen::Vector3d::Constant(std::numeric_limits<double>::infinity());
      Eigen::Vector3d hi = -lo;
      for (int k = begin; k < end; ++k) {
        const Eigen::Vector3d q = at(d, k).cwiseProduct(inv_e);
        lo = lo.cwiseMin(q);
        hi = hi.cwiseMax(q);
      }
      // Cells per axis the inflated box spans, at most (extent + act) / cell + 2.
      const Eigen::Array3d span = ((hi - lo).array() + act) / cell + 2.0;
      if (span.prod() <= 8.0 * (end - begin)) {
        insert_box(out, c, d, lo, hi);
        continue;
      }
      for (int k = begin; k < end; ++k) {
        const Eigen::Vector3d q = at(d, k).cwiseProduct(inv_e);
        insert_box(out, c, d, q, q);
      }
    }
    // Points of one chunk may share cells; one entry per cell and drone.
    std::sort(out.begin(), out.end());
    out.erase(std::unique(out.begin(), out.end(),
                          [](const CellEntry& a, const CellEntry& b) { return a.key == b.key; }),
              out.end());
  });
  std::vector<CellEntry> entries;
  for (auto& v : per_drone) entries.insert(entries.end(), v.begin(), v.end());
  tbb::parallel_sort(entries.begin(), entries.end());

  std::vector<std::uint64_t> candidates;
  for (std::size_t a = 0; a < entries.size();) {
    std::size_t b = a;
    while (b < entries.size() && entries[b].key == entries[a].key) ++b;
    for (std::size_t i = a; i < b; ++i) {
      for (std::size_t j = i + 1; j < b; ++j) {
        candidates.push_back(static_cast<std::uint64_t>(entries[i].drone) << 32 |
                             static_cast<std::uint32_t>(entries[j].drone));
      }
    }
    a = b;
  }
  tbb::parallel_sort(candidates.begin(), candidates.end());
  candidates.erase(std::unique(candidates.begin(), candidates.end()), candidates.end());

  // Narrow phase: the time-aligned minimum normalised distance of each candidate pair.
  std::vector<double> distance(candidates.size());
  tbb::parallel_for(std::size_t{0}, candidates.size(), [&](std::size_t c) {
    const int i = static_cast<int>(candidates[c] >> 32);
    const int j = static_cast<int>(candidates[c] & 0xffffffffu);
    double best = std::numeric_limits<double>::infinity();
    for (int k = 0; k < points; ++k) {
      best = std::min(best, (at(i, k) - at(j, k)).cwiseProduct(inv_e).squaredNorm());
    }
    distance[c] = std::sqrt(best);
  });

  std::vector<std::vector<std::pair<double, int>>> lists(static_cast<std::size_t>(n));
  NeighbourSets out;
  for (std::size_t c = 0; c < candidates.size(); ++c) {
    if (distance[c] >= act) continue;
    const int i = static_cast<int>(candidates[c] >> 32);
    const int j = static_cast<int>(candidates[c] & 0xffffffffu);
    lists[static_cast<std::size_t>(i)].push_back({distance[c], j});
    lists[static_cast<std::size_t>(j)].push_back({distance[c], i});
    ++out.pair_count;
  }
  // Each drone's max_neighbours closest; with `symmetric` the sets are then made symmetric (j is
  // i's neighbour iff i is j's): with separating planes each drone keeps only its own half of a
  // pair's plane (drone_solver.h), so a pair that only one of the two kept is not separated.
  const auto cap = static_cast<std::size_t>(std::max(0, settings.max_neighbours));
  std::vector<std::vector<std::pair<double, int>>> kept(static_cast<std::size_t>(n));
  for (int d = 0; d < n; ++d) {
    auto& list = lists[static_cast<std::size_t>(d)];
    std::sort(list.begin(), list.end());
    list.resize(std::min(list.size(), cap));
  }
  for (int d = 0; d < n; ++d) {
    for (const auto& [dist, j] : lists[static_cast<std::size_t>(d)]) {
      kept[static_cast<std::size_t>(d)].push_back({dist, j});
      if (settings.symmetric) kept[static_cast<std::size_t>(j)].push_back({dist, d});
    }
  }
  out.offsets.assign(static_cast<std::size_t>(n) + 1, 0);
  for (int d = 0; d < n; ++d) {
    auto& list = kept[static_cast<std::size_t>(d)];
    std::sort(list.begin(), list.end());
    list.erase(std::unique(list.begin(), list.end()), list.end());
    for (const auto& [dist, j] : list) {
      out.indices.push_back(j);
      out.distances.push_back(dist);
    }
    out.offsets[static_cast<std::size_t>(d) + 1] = static_cast<int>(out.indices.size());
  }
  return out;
}

}  // namespace swan::safety
