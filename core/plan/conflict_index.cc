#include "core/plan/conflict_index.h"

#include <algorithm>
#include <cmath>
#include <limits>

namespace swan::plan {

ConflictIndex::ConflictIndex(int drones, double end_s, double sample_s,
                             const Eigen::Vector3d& envelope_m)
    : drones_(drones),
      sample_s_(sample_s),
      samples_(static_cast<int>(std::floor(end_s / sample_s)) + 1),
      inv_envelope_(envelope_m.cwiseInverse()),
      // Cells a few envelopes wide: a chunk's path and its neighbours touch few of them.
      cell_m_(std::max(1e-3, 4.0 * envelope_m.maxCoeff())),
      positions_(static_cast<std::size_t>(samples_) * static_cast<std::size_t>(drones),
                 Eigen::Vector3f::Constant(std::numeric_limits<float>::quiet_NaN())),
      chunks_(static_cast<std::size_t>((samples_ + kChunkSamples - 1) / kChunkSamples)),
      stamp_(static_cast<std::size_t>(drones), 0) {}

std::pair<int, int> ConflictIndex::SampleRange(double t0, double t1) const {
  const int first = std::max(0, static_cast<int>(std::ceil(t0 / sample_s_ - 1e-9)));
  const int last = std::min(samples_ - 1, static_cast<int>(std::floor(t1 / sample_s_ + 1e-9)));
  return {first, last};
}

long long ConflictIndex::CellKey(int cx, int cy, int cz) const {
  constexpr long long kSpan = 1 << 20;
  return ((static_cast<long long>(cx) + kSpan / 2) * kSpan + (cy + kSpan / 2)) * kSpan +
         (cz + kSpan / 2);
}

Eigen::Vector3i ConflictIndex::CellOf(const Eigen::Vector3d& p) const {
  return {static_cast<int>(std::floor(p.x() / cell_m_)),
          static_cast<int>(std::floor(p.y() / cell_m_)),
          static_cast<int>(std::floor(p.z() / cell_m_))};
}

void ConflictIndex::Commit(int drone, double t0, double t1, const PositionFn& position) {
  const auto [first, last] = SampleRange(t0, t1);
  for (int chunk_begin = first - first % kChunkSamples; chunk_begin <= last;
       chunk_begin += kChunkSamples) {
    const int lo = std::max(first, chunk_begin);
    const int hi = std::min(last, chunk_begin + kChunkSamples - 1);
    if (lo > hi) continue;
    Eigen::Vector3i cmin = Eigen::Vector3i::Constant(std::numeric_limits<int>::max());
    Eigen::Vector3i cmax = Eigen::Vector3i::Constant(std::numeric_limits<int>::min());
    for (int k = lo; k <= hi; ++k) {
      const Eigen::Vector3d p = position(k * sample_s_);
      positions_[static_cast<std::size_t>(k) * static_cast<std::size_t>(drones_) +
                 static_cast<std::size_t>(drone)] = p.cast<float>();
      const Eigen::Vector3i c = CellOf(p);
      cmin = cmin.cwiseMin(c);
      cmax = cmax.cwiseMax(c);
    }
    auto& cells = chunks_[static_cast<std::size_t>(chunk_begin / kChunkSamples)];
    for (int x = cmin.x(); x <= cmax.x(); ++x) {
      for (int y = cmin.y(); y <= cmax.y(); ++y) {
        for (int z = cmin.z(); z <= cmax.z(); ++z) {
          auto& list = cells[CellKey(x, y, z)];
          if (list.empty() || list.back() != drone) list.push_back(drone);
        }
      }
    }
  }
}

std::vector<int> ConflictIndex::ConflictsAt(int drone, double t, const Eigen::Vector3d& p) const {
  std::vector<int> out;
  const int k = std::clamp(static_cast<int>(std::lround(t / sample_s_)), 0, samples_ - 1);
  const auto& cells = chunks_[static_cast<std::size_t>(k / kChunkSamples)];
  const Eigen::Vector3d reach = inv_envelope_.cwiseInverse();
  const Eigen::Vector3i cmin = CellOf(p - reach);
  const Eigen::Vector3i cmax = CellOf(p + reach);
  const std::size_t row = static_cast<std::size_t>(k) * static_cast<std::size_t>(drones_);
  for (int x = cmin.x(); x <= cmax.x(); ++x) {
    for (int y = cmin.y(); y <= cmax.y(); ++y) {
      for (int z = cmin.z(); z <= cmax.z(); ++z) {
        const auto it = cells.find(CellKey(x, y, z));
        if (it == cells.end()) continue;
        for (int other : it->second) {
          if (other == drone) continue;
          const Eigen::Vector3f& q = positions_[row + static_cast<std::size_t>(other)];
          if (std::isnan(q.x())) continue;
          if ((p - q.cast<double>()).cwiseProduct(inv_envelope_).norm() < 1.0) {
            out.push_back(other);
          }
        }
      }
    }
  }
  std::sort(out.begin(), out.end());
  out.erase(std::unique(out.begin(), out.end()), out.end());
  return out;
}

std::optional<Conflict> ConflictIndex::FirstConflict(int drone, double t0, double t1,
                                                     const PositionFn& position,
                                                     const std::vector<int>& ignore) const {
  const auto [first, last] = SampleRange(t0, t1);
  const Eigen::Vector3d reach = inv_envelope_.cwiseInverse();
  std::vector<Eigen::Vector3d> path;
  std::vector<int> near;
  for (int chunk_begin = first - first % kChunkSamples; chunk_begin <= last;
       chunk_begin += kChunkSamples) {
    const int lo = std::max(first, chunk_begin);
    const int hi = std::min(last, chunk_begin + kChunkSamples - 1);
    if (lo > hi) continue;
    path.clear();
    Eigen::Vector3d pmin = Eigen::Vector3d::Constant(std::numeric_limits<double>::infinity());
    Eigen::Vector3d pmax = -pmin;
    for (int k = lo; k <= hi; ++k) {
      path.push_back(position(k * sample_s_));
      pmin = pmin.cwiseMin(path.back());
      pmax = pmax.cwiseMax(path.back());
    }
    const Eigen::Vector3i cmin = CellOf(pmin - reach);
    const Eigen::Vector3i cmax = CellOf(pmax + reach);
    const auto& cells = chunks_[static_cast<std::size_t>(chunk_begin / kChunkSamples)];
    near.clear();
    ++stamp_counter_;
    for (int x = cmin.x(); x <= cmax.x(); ++x) {
      for (int y = cmin.y(); y <= cmax.y(); ++y) {
        for (int z = cmin.z(); z <= cmax.z(); ++z) {
          const auto it = cells.find(CellKey(x, y, z));
          if (it == cells.end()) continue;
          for (int other : it->second) {
            if (other == drone || stamp_[static_cast<std::size_t>(other)] == stamp_counter_ ||
                std::binary_search(ignore.begin(), ignore.end(), other)) {
              continue;
            }
            stamp_[static_cast<std::size_t>(other)] = stamp_counter_;
            near.push_back(other);
          }
        }
      }
    }
    if (near.empty()) continue;
    std::sort(near.begin(), near.end());
    for (int k = lo; k <= hi; ++k) {
      const Eigen::Vector3d& p = path[static_cast<std::size_t>(k - lo)];
      const std::size_t row = static_cast<std::size_t>(k) * static_cast<std::size_t>(drones_);
      for (int other : near) {
        const Eigen::Vector3f& q = positions_[row + static_cast<std::size_t>(other)];
        if (std::isnan(q.x())) continue;
        const double d = (p - q.cast<double>()).cwiseProduct(inv_envelope_).norm();
        if (d < 1.0) return Conflict{other, k * sample_s_, d};
      }
    }
  }
  return std::nullopt;
}

}  // namespace swan::plan
