#include "core/safety/verify/verify.h"

#include <tbb/blocked_range.h>
#include <tbb/parallel_for.h>

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <functional>
#include <limits>
#include <map>
#include <optional>
#include <string>
#include <tuple>
#include <utility>
#include <vector>

#include "core/safety/verify/taylor.h"

namespace swan::safety {
namespace {

using internal::ForEachChunk;
using internal::LocalModel;
using internal::TaylorModel;

constexpr double kInf = std::numeric_limits<double>::infinity();
// Work split, fixed so the result does not depend on the thread count: intervals per block of the
// pair check, blocks per parallel wave (progress and cancellation are handled between waves),
// drones per wave of the per-drone checks.
constexpr std::int64_t kIntervalsPerBlock = 32;
constexpr std::int64_t kBlocksPerWave = 64;
// Intervals that share one neighbour grid (longer epochs: fewer grids, wider search radii).
constexpr std::size_t kIntervalsPerEpoch = 8;
// The longest span a drone's Taylor model is used for in the pair check before re-expanding (a
// longer span loosens the speed bound), and the longest chunk of the per-drone checks.
constexpr double kModelSpanS = 0.1;
constexpr int kDronesPerWave = 512;
// Share of the progress range taken by the pair check.
constexpr double kPairProgressShare = 0.8;
// Bisection stops below this width (s); the bound gap there is far below every tolerance.
constexpr double kMinWidthS = 1e-10;
// At most this many intervals (a guard against absurd rates or ranges).
constexpr double kMaxIntervals = 2e8;
// The grid search radius is widened by this (normalised) so that rounding can never make it
// find fewer candidates than the all-pairs reference.
constexpr double kSearchSlack = 1e-9;
// Grid coordinates are clamped to this many cells from the origin (far beyond any real show).
constexpr double kMaxCellCoordinate = 1e15;
// A contact is a normalised distance below this.
constexpr double kContactThreshold = 1.0 - kVerdictTolerance;
// When no pair comes within the threshold, it grows by this factor, up to kMaxThreshold
// envelope radii, until one does.
constexpr double kThresholdGrowth = 4.0;
constexpr double kMaxThreshold = 100.0;

// One drone as the verifier sees it.
struct Track {
  const PiecewisePolynomial* path = nullptr;
  // Spans [begin, end) of non-ground phases, sorted; unused when always_airborne.
  std::vector<std::pair<double, double>> airborne;
  bool always_airborne = true;
};

// Finite-difference accelerations of sampled positions (VerifySamples).
struct SampledAccel {
  const std::vector<Eigen::Matrix3Xd>* positions = nullptr;
  double t0_s = 0.0;
  double dt_s = 0.0;
};

struct Problem {
  std::vector<Track> tracks;
  CertificateLimits limits;
  Eigen::Vector3d scale = Eigen::Vector3d::Ones();  // S = diag(1/r_xy, 1/r_xy, 1/r_z)
  double t0 = 0.0;
  double t1 = 0.0;
  std::int64_t intervals = 0;
  double threshold = 2.0;  // candidate pairs: first-order bound below this
  PairSearch search = PairSearch::kGrid;
  std::optional<SampledAccel> sampled_accel;

  [[nodiscard]] int DroneCount() const { return static_cast<int>(tracks.size()); }
  [[nodiscard]] double Time(std::int64_t s) const {
    if (s >= intervals) return t1;
    return t0 + (t1 - t0) * static_cast<double>(s) / static_cast<double>(intervals);
  }
  [[nodiscard]] Eigen::Vector3d Normalised(int drone, double t) const {
    return tracks[static_cast<std::size_t>(drone)].path->Evaluate(t).cwiseProduct(scale);
  }
};

struct Best {
  double value = kInf;
  double time = 0.0;
};

// The hull of the airborne times of `track` within [a, b]; nullopt when grounded throughout.
std::optional<std::pair<double, double>> AirborneWindow(const Track& track, double a, double b) {
  if (track.always_airborne) return std::pair{a, b};
  const auto& spans = track.airborne;
  const auto first = std::upper_bound(spans.begin(), spans.end(), a,
                                      [](double t, const auto& span) { return t < span.second; });
  if (first == spans.end() || first->first > b) return std::nullopt;
  const auto after = std::upper_bound(spans.begin(), spans.end(), b,
                                      [](double t, const auto& span) { return t < span.first; });
  const double lo = std::max(a, first->first);
  const double hi = std::min(b, std::prev(after)->second);
  if (lo > hi) return std::nullopt;
  return std::pair{lo, hi};
}

// Calls f(start, end, relative model) for the chunks of [a, b] on which both drones are one
// polynomial each; the model is S (p_i - p_j) about `start`.
template <typename F>
void ForEachPairChunk(const Problem& problem, int i, int j, double a, double b, F&& f) {
  struct Chunk {
    double start, end;
    int piece;
  };
  const PiecewisePolynomial& pi = *problem.tracks[static_cast<std::size_t>(i)].path;
  const PiecewisePolynomial& pj = *problem.tracks[static_cast<std::size_t>(j)].path;
  std::vector<Chunk> ci;
  std::vector<Chunk> cj;
  ForEachChunk(pi, a, b, [&](double s, double e, int p) { ci.push_back({s, e, p}); });
  ForEachChunk(pj, a, b, [&](double s, double e, int p) { cj.push_back({s, e, p}); });
  std::size_t u = 0;
  std::size_t v = 0;
  double cur = a;
  while (u < ci.size() && v < cj.size()) {
    const double end = std::min(ci[u].end, cj[v].end);
    const TaylorModel rel = LocalModel(pi, ci[u].piece, cur)
                                .Minus(LocalModel(pj, cj[v].piece, cur))
                                .Scaled(problem.scale);
    f(cur, end, rel);
    if (end >= b) break;
    if (ci[u].end <= end) ++u;
    if (cj[v].end <= end) ++v;
    cur = end;
  }
}

// A lower bound of ||rel(s)|| on [0, w], and where the linear part comes closest.
std::pair<double, double> DistanceLowerBound(const TaylorModel& rel, double w) {
  const Eigen::Vector3d& p0 = rel.b[0];
  const Eigen::Vector3d p1 = rel.degree >= 1 ? rel.b[1] : Eigen::Vector3d::Zero();
  const double speed2 = p1.squaredNorm();
  const double s = speed2 > 0.0 ? std::clamp(-p0.dot(p1) / speed2, 0.0, w) : 0.0;
  return {(p0 + p1 * s).norm() - rel.Remainder(w), s};
}

// Branch and bound for min over [0, w] of ||rel(s)||, improving `best` (time t_c + s); stops
// where the bound shows no improvement by more than kDistanceTolerance is possible.
void RefineMinDistance(const TaylorModel& rel, double t_c, double w, Best& best) {
  const auto [lower, s_star] = DistanceLowerBound(rel, w);
  const double value = rel.Value(s_star).norm();
  if (value < best.value) best = {value, t_c + s_star};
  if (lower >= best.value - kDistanceTolerance || w <= kMinWidthS) return;
  const double half = 0.5 * w;
  const TaylorModel right = rel.Shifted(half);
  if (s_star <= half) {
    RefineMinDistance(rel, t_c, half, best);
    RefineMinDistance(right, t_c + half, half, best);
  } else {
    RefineMinDistance(right, t_c + half, half, best);
    RefineMinDistance(rel, t_c, half, best);
  }
}

// The first time in [t_c, t_c + w] at which ||rel|| < kContactThreshold (to kMinWidthS).
std::optional<double> FirstContact(const TaylorModel& rel, double t_c, double w) {
  if (rel.b[0].norm() < kContactThreshold) return t_c;
  const auto [lower, s_star] = DistanceLowerBound(rel, w);
  if (lower >= kContactThreshold) return std::nullopt;
  if (w <= kMinWidthS) {
    if (rel.Value(s_star).norm() < kContactThreshold) return t_c + s_star;
    return std::nullopt;
  }
  const double half = 0.5 * w;
  if (auto t = FirstContact(rel, t_c, half)) return t;
  return FirstContact(rel.Shifted(half), t_c + half, half);
}

// Branch and bound for max over [0, w] of ||g(s)||.
void RefineMaxNorm(const TaylorModel& g, double t_c, double w, Best& best) {
  const double v0 = g.b[0].norm();
  const double v1 = g.Value(w).norm();
  if (-v0 < best.value) best = {-v0, t_c};
  if (-v1 < best.value) best = {-v1, t_c + w};
  const Eigen::Vector3d slope = g.degree >= 1 ? g.b[1] : Eigen::Vector3d::Zero();
  const double upper = std::max(v0, (g.b[0] + slope * w).norm()) + g.Remainder(w);
  if (-upper >= best.value - kDistanceTolerance || w <= kMinWidthS) return;
  const double half = 0.5 * w;
  RefineMaxNorm(g, t_c, half, best);
  RefineMaxNorm(g.Shifted(half), t_c + half, half, best);
}

double Margin(const Eigen::Vector3d& p, const CertificateLimits& limits) {
  return std::min((p - limits.geofence_min_m).minCoeff(), (limits.geofence_max_m - p).minCoeff());
}

double MarginLowerBound(const TaylorModel& p, double w, const CertificateLimits& limits) {
  const Eigen::Vector3d slope = p.degree >= 1 ? p.b[1] : Eigen::Vector3d::Zero();
  const Eigen::Vector3d end = p.b[0] + slope * w;
  const Eigen::Vector3d rem = p.AxisRemainder(w);
  const Eigen::Vector3d lo = p.b[0].cwiseMin(end) - rem;
  const Eigen::Vector3d hi = p.b[0].cwiseMax(end) + rem;
  return std::min((lo - limits.geofence_min_m).minCoeff(), (limits.geofence_max_m - hi).minCoeff());
}

// Branch and bound for min over [0, w] of the geofence margin of p(s).
void RefineMinMargin(const TaylorModel& p, double t_c, double w, const CertificateLimits& limits,
                     Best& best) {
  const double m0 = Margin(p.b[0], limits);
  const double m1 = Margin(p.Value(w), limits);
  if (m0 < best.value) best = {m0, t_c};
  if (m1 < best.value) best = {m1, t_c + w};
  if (MarginLowerBound(p, w, limits) >= best.value - kDistanceTolerance || w <= kMinWidthS) return;
  const double half = 0.5 * w;
  RefineMinMargin(p, t_c, half, limits, best);
  RefineMinMargin(p.Shifted(half), t_c + half, half, limits, best);
}

// ---------------------------------------------------------------------------------------------
// The pair check, one block of intervals at a time.

struct Candidate {
  std::int64_t s = 0;  // interval index
  int i = 0;           // i < j
  int j = 0;
  double a = 0.0;  // the pair's airborne window in the interval
  double b = 0.0;
  double da = 0.0;  // normalised distances at a and b
  double db = 0.0;
  double lower = 0.0;  // first-order lower bound of the distance on [a, b]
};

struct PairExtreme {
  double value = kInf;
  int i = -1;
  int j = -1;
  double time = 0.0;
};

struct Violation {
  int i = 0;
  int j = 0;
  double first_time = 0.0;
  double min_value = kInf;
  double min_time = 0.0;
};

struct BlockResult {
  PairExtreme best;
  std::vector<Violation> violations;  // sorted by (i, j)
};

void Improve(PairExtreme& best, double value, int i, int j, double time) {
  if (value < best.value) best = {value, i, j, time};
}

class BlockChecker {
 public:
  explicit BlockChecker(const Problem& problem) : problem_(problem) {}

  BlockResult Run(std::int64_t s_begin, std::int64_t s_end) {
    const int n = problem_.DroneCount();
    const auto count = static_cast<std::size_t>(s_end - s_begin);
    const auto nn = static_cast<std::size_t>(n);
    q_.assign((count + 1) * nn, Eigen::Vector3d::Zero());
    speed_.assign(count * nn, 0.0);
    window_.assign(count * nn, std::nullopt);
    for (int d = 0; d < n; ++d) PrepareDrone(d, s_begin, s_end);

    candidates_.clear();
    if (problem_.search == PairSearch::kAllPairs) {
      FindCandidatesAllPairs(s_begin, count);
    } else {
      for (std::size_t k0 = 0; k0 < count; k0 += kIntervalsPerEpoch) {
        FindCandidatesGrid(s_begin, k0, std::min(count, k0 + kIntervalsPerEpoch));
      }
    }
    // Generation order depends on the search structure; the canonical order does not.
    std::sort(candidates_.begin(), candidates_.end(), [](const Candidate& x, const Candidate& y) {
      return std::tie(x.s, x.i, x.j) < std::tie(y.s, y.i, y.j);
    });

    BlockResult result;
    for (const Candidate& c : candidates_) {
      Improve(result.best, c.da, c.i, c.j, c.a);
      Improve(result.best, c.db, c.i, c.j, c.b);
    }
    FindViolations(result);
    RefineGlobalMinimum(result.best);
    return result;
  }

 private:
  // Samples, speed bounds and airborne windows of drone d on the block's intervals. The path is
  // re-expanded (Taylor model about the current time) at the block start, at each breakpoint and
  // at least every kModelSpanS; between, positions come from the model and the bound of ||S v||
  // over [u, t] (u the expansion point) covers every interval inside.
  void PrepareDrone(int d, std::int64_t s_begin, std::int64_t s_end) {
    const Track& track = problem_.tracks[static_cast<std::size_t>(d)];
    const PiecewisePolynomial& path = *track.path;
    const auto bp = path.Breakpoints();
    const auto n = static_cast<std::size_t>(problem_.DroneCount());
    const auto di = static_cast<std::size_t>(d);
    TaylorModel model;
    std::array<double, TaylorModel::kMaxTerms> norms{};
    double u = 0.0;
    double segment_end = 0.0;
    auto seek = [&](double t) {
      int piece;
      if (t < bp.front()) {
        piece = internal::kHoldBefore;
        segment_end = bp.front();
      } else if (t >= bp.back()) {
        piece = internal::kHoldAfter;
        segment_end = kInf;
      } else {
        piece = path.PieceIndex(t);
        segment_end = bp[static_cast<std::size_t>(piece) + 1];
      }
      u = t;
      model = LocalModel(path, piece, t).Scaled(problem_.scale);
      for (int m = 0; m <= model.degree; ++m) {
        norms[static_cast<std::size_t>(m)] = model.b[static_cast<std::size_t>(m)].norm();
      }
    };
    // sum_{m >= 1} m ||b_m|| w^(m-1): a bound of ||S v|| over [u, u + w].
    auto slope_bound = [&](double w) {
      double sum = 0.0;
      for (int m = model.degree; m >= 1; --m) {
        sum = sum * w + static_cast<double>(m) * norms[static_cast<std::size_t>(m)];
      }
      return sum;
    };
    for (std::int64_t s = s_begin; s <= s_end; ++s) {
      const auto k = static_cast<std::size_t>(s - s_begin);
      const double a = problem_.Time(s);
      if (s == s_begin || a >= segment_end || a - u > kModelSpanS) seek(a);
      q_[k * n + di] = model.Value(a - u);
      if (s == s_end) break;
      const double b = problem_.Time(s + 1);
      double speed = 0.0;
      while (true) {
        const double hi = std::min(b, segment_end);
        speed = std::max(speed, slope_bound(hi - u));
        if (hi >= b) break;
        seek(hi);
      }
      speed_[k * n + di] = speed;
      window_[k * n + di] = AirborneWindow(track, a, b);
    }
  }

  // Tests pair (i, j) on interval k of the block: both airborne there and close enough that the
  // first-order bound can fall below the threshold.
  void TestInterval(std::int64_t s_begin, std::size_t k, int i, int j) {
    const auto n = static_cast<std::size_t>(problem_.DroneCount());
    const auto ui = static_cast<std::size_t>(i);
    const auto uj = static_cast<std::size_t>(j);
    if (!window_[k * n + ui] || !window_[k * n + uj]) return;
    const std::int64_t s = s_begin + static_cast<std::int64_t>(k);
    const double a = problem_.Time(s);
    const double b = problem_.Time(s + 1);
    const double vsum = speed_[k * n + ui] + speed_[k * n + uj];
    const double d = (q_[k * n + ui] - q_[k * n + uj]).norm();
    if (!(d < problem_.threshold + vsum * (b - a) + kSearchSlack)) return;
    if (i > j) std::swap(i, j);
    Consider(s, k, i, j, a, b, vsum);
  }

  // The reference: every pair on every interval.
  void FindCandidatesAllPairs(std::int64_t s_begin, std::size_t count) {
    const int n = problem_.DroneCount();
    for (std::size_t k = 0; k < count; ++k) {
      for (int i = 0; i < n; ++i) {
        for (int j = i + 1; j < n; ++j) TestInterval(s_begin, k, i, j);
      }
    }
  }

  // Intervals [k0, k1) of the block with one grid, built at the epoch's first sample in
  // normalised coordinates. Over the epoch (duration T) drone i moves at most V_i T, where V_i is
  // its largest interval bound there, so a pair that passes TestInterval on any interval of the
  // epoch is within threshold + (V_i + V_j) T at the first sample. Drone i searches radius
  // r_i = threshold + 2 V_i T; the drone with the larger radius (the lower index on ties) finds
  // the pair, and only that one reports it.
  void FindCandidatesGrid(std::int64_t s_begin, std::size_t k0, std::size_t k1) {
    const auto n = static_cast<std::size_t>(problem_.DroneCount());
    const double span = problem_.Time(s_begin + static_cast<std::int64_t>(k1)) -
                        problem_.Time(s_begin + static_cast<std::int64_t>(k0));
    items_.clear();
    epoch_speed_.assign(n, 0.0);
    double speed_sum = 0.0;
    for (std::size_t d = 0; d < n; ++d) {
      bool airborne = false;
      double speed = 0.0;
      for (std::size_t k = k0; k < k1; ++k) {
        airborne = airborne || window_[k * n + d].has_value();
        speed = std::max(speed, speed_[k * n + d]);
      }
      if (!airborne) continue;
      epoch_speed_[d] = speed;
      items_.push_back(static_cast<int>(d));
      speed_sum += speed;
    }
    if (items_.size() < 2) return;
    const double threshold = problem_.threshold;
    const double mean_speed = speed_sum / static_cast<double>(items_.size());
    const double cell = threshold + 2.0 * mean_speed * span + kSearchSlack;
    auto coord = [&](double x) {
      return static_cast<std::int64_t>(
          std::floor(std::clamp(x / cell, -kMaxCellCoordinate, kMaxCellCoordinate)));
    };
    cells_.clear();
    for (int d : items_) {
      const Eigen::Vector3d& p = q_[k0 * n + static_cast<std::size_t>(d)];
      cells_.push_back({coord(p.z()), coord(p.y()), coord(p.x()), d});
    }
    std::sort(cells_.begin(), cells_.end());
    auto radius = [&](int d) {
      return threshold + 2.0 * epoch_speed_[static_cast<std::size_t>(d)] * span + kSearchSlack;
    };
    for (int i : items_) {
      const double ri = radius(i);
      const Eigen::Vector3d& p = q_[k0 * n + static_cast<std::size_t>(i)];
      auto visit = [&](int j) {
        const double rj = radius(j);
        if (j == i || !(ri > rj || (ri == rj && i < j))) return;
        const double vsum =
            epoch_speed_[static_cast<std::size_t>(i)] + epoch_speed_[static_cast<std::size_t>(j)];
        const double d = (p - q_[k0 * n + static_cast<std::size_t>(j)]).norm();
        if (!(d < threshold + vsum * span + kSearchSlack)) return;
        for (std::size_t k = k0; k < k1; ++k) TestInterval(s_begin, k, i, j);
      };
      const std::int64_t x0 = coord(p.x() - ri);
      const std::int64_t x1 = coord(p.x() + ri);
      const std::int64_t y0 = coord(p.y() - ri);
      const std::int64_t y1 = coord(p.y() + ri);
      const std::int64_t z0 = coord(p.z() - ri);
      const std::int64_t z1 = coord(p.z() + ri);
      const double cell_count = static_cast<double>(x1 - x0 + 1) *
                                static_cast<double>(y1 - y0 + 1) * static_cast<double>(z1 - z0 + 1);
      if (cell_count > static_cast<double>(items_.size())) {
        for (int j : items_) visit(j);
        continue;
      }
      for (std::int64_t z = z0; z <= z1; ++z) {
        for (std::int64_t y = y0; y <= y1; ++y) {
          auto it = std::lower_bound(cells_.begin(), cells_.end(),
                                     CellEntry{z, y, x0, std::numeric_limits<int>::min()});
          for (; it != cells_.end() && it->z == z && it->y == y && it->x <= x1; ++it) {
            visit(it->drone);
          }
        }
      }
    }
  }

  void Consider(std::int64_t s, std::size_t k, int i, int j, double a, double b, double vsum) {
    const auto n = static_cast<std::size_t>(problem_.DroneCount());
    const auto& wi = *window_[k * n + static_cast<std::size_t>(i)];
    const auto& wj = *window_[k * n + static_cast<std::size_t>(j)];
    const double lo = std::max(wi.first, wj.first);
    const double hi = std::min(wi.second, wj.second);
    if (lo > hi) return;
    auto distance = [&](double t, std::size_t row) {
      if (t == (row == k ? a : b)) {
        return (q_[row * n + static_cast<std::size_t>(i)] -
                q_[row * n + static_cast<std::size_t>(j)])
            .norm();
      }
      return (problem_.Normalised(i, t) - problem_.Normalised(j, t)).norm();
    };
    const double da = distance(lo, k);
    const double db = distance(hi, k + 1);
    // The distance is Lipschitz with constant V_i + V_j on the interval (header comment).
    const double lower = 0.5 * (da + db - vsum * (hi - lo));
    if (!(lower < problem_.threshold)) return;
    candidates_.push_back({s, i, j, lo, hi, da, db, lower});
  }

  void FindViolations(BlockResult& result) {
    std::vector<const Candidate*> close;
    for (const Candidate& c : candidates_) {
      if (c.lower < kContactThreshold) close.push_back(&c);
    }
    std::sort(close.begin(), close.end(), [](const Candidate* x, const Candidate* y) {
      return std::tie(x->i, x->j, x->s) < std::tie(y->i, y->j, y->s);
    });
    for (std::size_t u = 0; u < close.size();) {
      std::size_t v = u;
      while (v < close.size() && close[v]->i == close[u]->i && close[v]->j == close[u]->j) ++v;
      std::optional<double> first;
      Best pair_best;
      for (std::size_t w = u; w < v; ++w) {
        const Candidate& c = *close[w];
        ForEachPairChunk(problem_, c.i, c.j, c.a, c.b,
                         [&](double start, double end, const TaylorModel& rel) {
                           if (!first) first = FirstContact(rel, start, end - start);
                           RefineMinDistance(rel, start, end - start, pair_best);
                         });
      }
      if (first) {
        result.violations.push_back(
            {close[u]->i, close[u]->j, *first, pair_best.value, pair_best.time});
        Improve(result.best, pair_best.value, close[u]->i, close[u]->j, pair_best.time);
      }
      u = v;
    }
  }

  void RefineGlobalMinimum(PairExtreme& best) {
    order_.clear();
    for (const Candidate& c : candidates_) order_.push_back(&c);
    std::sort(order_.begin(), order_.end(), [](const Candidate* x, const Candidate* y) {
      return std::tie(x->lower, x->s, x->i, x->j) < std::tie(y->lower, y->s, y->i, y->j);
    });
    for (const Candidate* c : order_) {
      if (c->lower >= best.value - kDistanceTolerance) break;
      ForEachPairChunk(problem_, c->i, c->j, c->a, c->b,
                       [&](double start, double end, const TaylorModel& rel) {
                         Best local{best.value, best.time};
                         RefineMinDistance(rel, start, end - start, local);
                         Improve(best, local.value, c->i, c->j, local.time);
                       });
    }
  }

  struct CellEntry {
    std::int64_t z, y, x;
    int drone;
    bool operator<(const CellEntry& o) const {
      return std::tie(z, y, x, drone) < std::tie(o.z, o.y, o.x, o.drone);
    }
  };

  const Problem& problem_;
  std::vector<Eigen::Vector3d> q_;  // (interval samples of the block + 1) x drones
  std::vector<double> speed_;       // intervals x drones: bound of ||S v||
  std::vector<std::optional<std::pair<double, double>>> window_;  // intervals x drones
  std::vector<int> items_;
  std::vector<double> epoch_speed_;
  std::vector<CellEntry> cells_;
  std::vector<Candidate> candidates_;
  std::vector<const Candidate*> order_;
};

// ---------------------------------------------------------------------------------------------
// The per-drone checks.

struct DroneResult {
  Best speed;   // value holds -max
  Best accel;   // value holds -max
  Best margin;  // min
  double jump_m = 0.0;
  double jump_time = 0.0;
};

DroneResult CheckDrone(const Problem& problem, int d) {
  const PiecewisePolynomial& path = *problem.tracks[static_cast<std::size_t>(d)].path;
  const CertificateLimits& limits = problem.limits;
  const bool analytic_accel = !problem.sampled_accel;
  struct Chunk {
    double start, end;
    int piece;
    double speed_upper, accel_upper, margin_lower;
  };
  std::vector<Chunk> chunks;
  DroneResult r;
  auto upper_norm = [](const TaylorModel& g, double w) {
    const Eigen::Vector3d slope = g.degree >= 1 ? g.b[1] : Eigen::Vector3d::Zero();
    return std::max(g.b[0].norm(), (g.b[0] + slope * w).norm()) + g.Remainder(w);
  };
  auto visit = [&](double start, double end, int piece) {
    const TaylorModel p = LocalModel(path, piece, start);
    const double w = end - start;
    const TaylorModel v = p.Derivative(1);
    const TaylorModel acc = p.Derivative(2);
    const double v0 = v.b[0].norm();
    const double v1 = v.Value(w).norm();
    if (-v0 < r.speed.value) r.speed = {-v0, start};
    if (-v1 < r.speed.value) r.speed = {-v1, end};
    if (analytic_accel) {
      const double a0 = acc.b[0].norm();
      const double a1 = acc.Value(w).norm();
      if (-a0 < r.accel.value) r.accel = {-a0, start};
      if (-a1 < r.accel.value) r.accel = {-a1, end};
    }
    const double m0 = Margin(p.b[0], limits);
    const double m1 = Margin(p.Value(w), limits);
    if (m0 < r.margin.value) r.margin = {m0, start};
    if (m1 < r.margin.value) r.margin = {m1, end};
    chunks.push_back({start, end, piece, upper_norm(v, w),
                      analytic_accel ? upper_norm(acc, w) : 0.0, MarginLowerBound(p, w, limits)});
  };
  // Each polynomial piece in [t0, t1], cut into equal chunks of at most kModelSpanS.
  ForEachChunk(path, problem.t0, problem.t1, [&](double start, double end, int piece) {
    const double width = end - start;
    const int parts = std::max(1, static_cast<int>(std::ceil(width / kModelSpanS)));
    for (int k = 0; k < parts; ++k) {
      const double a = start + width * k / parts;
      const double b = k + 1 == parts ? end : start + width * (k + 1) / parts;
      visit(a, b, piece);
    }
  });
  for (const Chunk& c : chunks) {
    const bool speed = -c.speed_upper < r.speed.value - kDistanceTolerance;
    const bool accel = analytic_accel && -c.accel_upper < r.accel.value - kDistanceTolerance;
    const bool margin = c.margin_lower < r.margin.value - kDistanceTolerance;
    if (!speed && !accel && !margin) continue;
    const TaylorModel p = LocalModel(path, c.piece, c.start);
    const double w = c.end - c.start;
    if (speed) RefineMaxNorm(p.Derivative(1), c.start, w, r.speed);
    if (accel) RefineMaxNorm(p.Derivative(2), c.start, w, r.accel);
    if (margin) RefineMinMargin(p, c.start, w, limits, r.margin);
  }
  if (problem.sampled_accel) {
    const SampledAccel& sa = *problem.sampled_accel;
    const auto& pos = *sa.positions;
    const double inv_dt2 = 1.0 / (sa.dt_s * sa.dt_s);
    for (std::size_t k = 1; k + 1 < pos.size(); ++k) {
      const double t = sa.t0_s + static_cast<double>(k) * sa.dt_s;
      if (t < problem.t0 || t > problem.t1) continue;
      const double a =
          (pos[k + 1].col(d) - 2.0 * pos[k].col(d) + pos[k - 1].col(d)).norm() * inv_dt2;
      if (-a < r.accel.value) r.accel = {-a, t};
    }
  }
  // Position continuity at the breakpoints inside the checked range.
  const auto bp = path.Breakpoints();
  for (int piece = 0; piece + 1 < path.PieceCount(); ++piece) {
    const double t = bp[static_cast<std::size_t>(piece) + 1];
    if (t < problem.t0 || t > problem.t1) continue;
    const double width = t - bp[static_cast<std::size_t>(piece)];
    const Eigen::Vector3d left =
        LocalModel(path, piece, bp[static_cast<std::size_t>(piece)]).Value(width);
    const Eigen::Vector3d right = LocalModel(path, piece + 1, t).b[0];
    const double jump = (left - right).norm();
    if (jump > r.jump_m) {
      r.jump_m = jump;
      r.jump_time = t;
    }
  }
  return r;
}

// ---------------------------------------------------------------------------------------------
// Assembly.

std::string Format(const char* format, double a, double b = 0.0, double c = 0.0) {
  char buffer[256];
  std::snprintf(buffer, sizeof buffer, format, a, b, c);
  return buffer;
}

Diagnostic ErrorDiagnostic(std::string code, int drone, double time, std::string message) {
  Diagnostic d;
  d.severity = Severity::kError;
  d.code = std::move(code);
  d.drone = drone;
  d.time_s = time;
  d.message = std::move(message);
  return d;
}

// Per-drone violations of one check, worst first, capped, with a summary when capped.
struct DroneFinding {
  int drone;
  double value;
  double time;
};

void AddDroneFindings(std::vector<DroneFinding> findings, bool larger_is_worse,
                      const std::string& code, const std::string& what,
                      const std::function<std::string(const DroneFinding&)>& message,
                      Diagnostics& out) {
  std::stable_sort(findings.begin(), findings.end(),
                   [&](const DroneFinding& x, const DroneFinding& y) {
                     return larger_is_worse ? x.value > y.value : x.value < y.value;
                   });
  const std::size_t shown = std::min<std::size_t>(findings.size(), kMaxDiagnosticsPerCheck);
  for (std::size_t k = 0; k < shown; ++k) {
    out.push_back(ErrorDiagnostic(code, findings[k].drone, findings[k].time, message(findings[k])));
  }
  if (findings.size() > shown) {
    Diagnostic d;
    d.severity = Severity::kError;
    d.code = code + "-count";
    d.message = std::to_string(findings.size()) + " drones " + what + " (the worst " +
                std::to_string(shown) + " are listed)";
    out.push_back(std::move(d));
  }
}

Expected<void> CheckCancelled(const Progress& progress) {
  if (progress.IsCancelled()) {
    return MakeError(ErrorCode::kCancelled, "verification cancelled");
  }
  return {};
}

// One pass of the pair check at problem.threshold, parallel over fixed blocks, reduced in block
// order into `best` and `violations` (both reset).
Expected<void> RunPairPass(const Problem& problem, const Progress& progress, PairExtreme& best,
                           std::map<std::pair<int, int>, Violation>& violations) {
  const std::int64_t blocks = (problem.intervals + kIntervalsPerBlock - 1) / kIntervalsPerBlock;
  std::vector<BlockResult> block_results(static_cast<std::size_t>(blocks));
  for (std::int64_t wave = 0; wave < blocks; wave += kBlocksPerWave) {
    if (auto ok = CheckCancelled(progress); !ok) return ok;
    const std::int64_t wave_end = std::min(blocks, wave + kBlocksPerWave);
    tbb::parallel_for(tbb::blocked_range<std::int64_t>(wave, wave_end, 1),
                      [&](const tbb::blocked_range<std::int64_t>& range) {
                        BlockChecker checker(problem);
                        for (std::int64_t blk = range.begin(); blk != range.end(); ++blk) {
                          const std::int64_t s0 = blk * kIntervalsPerBlock;
                          const std::int64_t s1 =
                              std::min(problem.intervals, s0 + kIntervalsPerBlock);
                          block_results[static_cast<std::size_t>(blk)] = checker.Run(s0, s1);
                        }
                      });
    progress.Report(
        kPairProgressShare * static_cast<double>(wave_end) / static_cast<double>(blocks),
        "pair distances");
  }
  best = PairExtreme{};
  violations.clear();
  for (const BlockResult& r : block_results) {
    if (r.best.value < best.value) best = r.best;
    for (const Violation& v : r.violations) {
      auto [it, inserted] = violations.try_emplace({v.i, v.j}, v);
      if (!inserted && v.min_value < it->second.min_value) {
        it->second.min_value = v.min_value;
        it->second.min_time = v.min_time;
      }
    }
  }
  return {};
}

Expected<SafetyCertificate> Verify(Problem problem, const VerifyOptions& options,
                                   const std::string& default_method, const Progress& progress) {
  const int n = problem.DroneCount();
  SafetyCertificate cert;
  cert.limits = problem.limits;
  cert.method = options.method.empty() ? default_method : options.method;

  // The pair check. When no pair comes below the threshold, the true minimum is above it but
  // unknown; the check is repeated with a wider threshold until a pair is found (sparse shows
  // are cheap to check, so the widening costs little).
  PairExtreme best;
  std::map<std::pair<int, int>, Violation> violations;
  if (n >= 2) {
    while (true) {
      auto pass = RunPairPass(problem, progress, best, violations);
      if (!pass) return tl::unexpected(pass.error());
      if (best.value < problem.threshold || problem.threshold >= kMaxThreshold) break;
      problem.threshold = std::min(kMaxThreshold, problem.threshold * kThresholdGrowth);
    }
  }

  // The per-drone checks, parallel over drones, reduced in drone order.
  std::vector<DroneResult> drone_results(static_cast<std::size_t>(n));
  for (int wave = 0; wave < n; wave += kDronesPerWave) {
    if (auto ok = CheckCancelled(progress); !ok) return tl::unexpected(ok.error());
    const int wave_end = std::min(n, wave + kDronesPerWave);
    tbb::parallel_for(tbb::blocked_range<int>(wave, wave_end, 1),
                      [&](const tbb::blocked_range<int>& range) {
                        for (int d = range.begin(); d != range.end(); ++d) {
                          drone_results[static_cast<std::size_t>(d)] = CheckDrone(problem, d);
                        }
                      });
    progress.Report(kPairProgressShare + (1.0 - kPairProgressShare) *
                                             static_cast<double>(wave_end) / static_cast<double>(n),
                    "speed, acceleration and geofence");
  }

  cert.min_envelope_distance = {best.value, best.i, best.j, best.i >= 0 ? best.time : problem.t0};
  cert.max_speed_mps = {0.0, -1, -1, problem.t0};
  cert.max_accel_mps2 = {0.0, -1, -1, problem.t0};
  cert.min_geofence_margin_m = {kInf, -1, -1, problem.t0};
  std::vector<DroneFinding> fast, hard, outside, jumps;
  const double speed_limit = problem.limits.max_speed_mps * (1.0 + kVerdictTolerance);
  const double accel_limit = problem.limits.max_accel_mps2 * (1.0 + kVerdictTolerance);
  for (int d = 0; d < n; ++d) {
    const DroneResult& r = drone_results[static_cast<std::size_t>(d)];
    const double speed = -r.speed.value;
    const double accel = -r.accel.value;
    if (std::isfinite(speed) &&
        (cert.max_speed_mps.drone < 0 || speed > cert.max_speed_mps.value)) {
      cert.max_speed_mps = {speed, d, -1, r.speed.time};
    }
    if (std::isfinite(accel) &&
        (cert.max_accel_mps2.drone < 0 || accel > cert.max_accel_mps2.value)) {
      cert.max_accel_mps2 = {accel, d, -1, r.accel.time};
    }
    if (r.margin.value < cert.min_geofence_margin_m.value) {
      cert.min_geofence_margin_m = {r.margin.value, d, -1, r.margin.time};
    }
    if (speed > speed_limit) fast.push_back({d, speed, r.speed.time});
    if (accel > accel_limit) hard.push_back({d, accel, r.accel.time});
    if (r.margin.value < -kGeofenceToleranceM)
      outside.push_back({d, r.margin.value, r.margin.time});
    if (r.jump_m > kContinuityToleranceM) jumps.push_back({d, r.jump_m, r.jump_time});
  }

  // Diagnostics: pairs first (by first contact time), then drones (worst first).
  std::vector<Violation> pairs;
  for (const auto& [key, v] : violations) pairs.push_back(v);
  std::stable_sort(pairs.begin(), pairs.end(), [](const Violation& x, const Violation& y) {
    return std::tie(x.first_time, x.i, x.j) < std::tie(y.first_time, y.i, y.j);
  });
  const std::size_t shown = std::min<std::size_t>(pairs.size(), kMaxDiagnosticsPerCheck);
  for (std::size_t k = 0; k < shown; ++k) {
    const Violation& v = pairs[k];
    cert.diagnostics.push_back(ErrorDiagnostic(
        "verify.envelope", v.i, v.first_time,
        "drones " + std::to_string(v.i) + " and " + std::to_string(v.j) +
            Format(" enter each other's envelope at t = %.3f s (closest: %.3f envelope "
                   "radii at t = %.3f s)",
                   v.first_time, v.min_value, v.min_time)));
  }
  if (pairs.size() > shown) {
    Diagnostic d;
    d.severity = Severity::kError;
    d.code = "verify.envelope-count";
    d.message = std::to_string(pairs.size()) +
                " pairs of drones enter each other's envelope (the "
                "first " +
                std::to_string(shown) + " are listed)";
    cert.diagnostics.push_back(std::move(d));
  }
  AddDroneFindings(
      fast, true, "verify.speed", "exceed the speed limit",
      [&](const DroneFinding& f) {
        return "drone " + std::to_string(f.drone) +
               Format(" reaches %.3f m/s at t = %.3f s (limit %.3f m/s)", f.value, f.time,
                      problem.limits.max_speed_mps);
      },
      cert.diagnostics);
  AddDroneFindings(
      hard, true, "verify.accel", "exceed the acceleration limit",
      [&](const DroneFinding& f) {
        return "drone " + std::to_string(f.drone) +
               Format(" reaches %.3f m/s^2 at t = %.3f s (limit %.3f m/s^2)", f.value, f.time,
                      problem.limits.max_accel_mps2);
      },
      cert.diagnostics);
  AddDroneFindings(
      outside, false, "verify.geofence", "leave the geofence",
      [&](const DroneFinding& f) {
        return "drone " + std::to_string(f.drone) +
               Format(" is %.3f m outside the geofence at t = %.3f s", -f.value, f.time);
      },
      cert.diagnostics);
  AddDroneFindings(
      jumps, true, "verify.path-jump", "have a path that jumps",
      [&](const DroneFinding& f) {
        return "drone " + std::to_string(f.drone) +
               Format("'s path jumps by %.6f m at t = %.3f s (a breakpoint)", f.value, f.time);
      },
      cert.diagnostics);
  if (n >= 2 && !(best.value < problem.threshold)) {
    Diagnostic d;
    d.severity = Severity::kInfo;
    d.code = "verify.far-apart";
    d.message = Format("no two airborne drones came within %.3f envelope radii of each other",
                       problem.threshold);
    cert.diagnostics.push_back(std::move(d));
  }

  cert.passed = pairs.empty() && !(best.value < kContactThreshold) && fast.empty() &&
                hard.empty() && outside.empty() && jumps.empty();
  if (!cert.passed) {
    Diagnostic d;
    d.severity = Severity::kError;
    d.code = "verify.failed";
    d.message = "the show fails its safety certificate; see the diagnostics above";
    cert.diagnostics.push_back(std::move(d));
  }
  progress.Report(1.0, "verified");
  return cert;
}

Expected<void> ValidateLimits(const CertificateLimits& limits) {
  SafetyCertificate probe;
  probe.limits = limits;
  if (auto ok = probe.Validate(); !ok) {
    return tl::unexpected(ok.error().WithContext("verify: invalid limits"));
  }
  return {};
}

// Fills the time range and sampling of `problem`.
Expected<void> SetRange(Problem& problem, const VerifyOptions& options, double default_end) {
  problem.t0 = options.time_begin_s;
  problem.t1 = options.time_end_s < 0.0 ? default_end : options.time_end_s;
  if (!(problem.t1 > problem.t0)) {
    return MakeError(ErrorCode::kInvalidArgument,
                     Format("verify: the time range [%.6g, %.6g] s is empty; set time_end_s "
                            "after time_begin_s (or -1 for the whole show)",
                            problem.t0, problem.t1));
  }
  const double intervals = std::ceil((problem.t1 - problem.t0) * options.sample_rate_hz);
  if (!(intervals <= kMaxIntervals)) {
    return MakeError(ErrorCode::kInvalidArgument,
                     Format("verify: %.3g sample intervals are too many; lower sample_rate_hz or "
                            "shorten the time range (at most %.3g)",
                            intervals, kMaxIntervals));
  }
  problem.intervals = std::max<std::int64_t>(1, static_cast<std::int64_t>(intervals));
  problem.threshold = std::max(1.0, options.exact_below_envelopes);
  problem.search = options.pair_search;
  return {};
}

Expected<Problem> MakeProblem(const std::vector<const PiecewisePolynomial*>& paths,
                              const std::vector<const std::vector<PhaseSpan>*>& phases,
                              const CertificateLimits& limits, const VerifyOptions& options) {
  if (auto ok = options.Validate(); !ok) return tl::unexpected(ok.error());
  if (auto ok = ValidateLimits(limits); !ok) return tl::unexpected(ok.error());
  Problem problem;
  problem.limits = limits;
  problem.scale = {1.0 / limits.envelope_radius_xy_m, 1.0 / limits.envelope_radius_xy_m,
                   1.0 / limits.envelope_radius_z_m};
  problem.tracks.resize(paths.size());
  for (std::size_t d = 0; d < paths.size(); ++d) {
    if (auto ok = paths[d]->Validate(); !ok) {
      return tl::unexpected(ok.error().WithContext("verify: drone " + std::to_string(d)));
    }
    Track& track = problem.tracks[d];
    track.path = paths[d];
    const std::vector<PhaseSpan>* spans = phases.empty() ? nullptr : phases[d];
    if (spans != nullptr && !spans->empty()) {
      if (auto ok = ValidatePhaseSpans(*spans); !ok) {
        return tl::unexpected(ok.error().WithContext("verify: drone " + std::to_string(d)));
      }
    }
    track.always_airborne = !options.ignore_grounded || spans == nullptr || spans->empty();
    if (!track.always_airborne) {
      for (const PhaseSpan& span : *spans) {
        if (span.phase != FlightPhase::kGround)
          track.airborne.emplace_back(span.begin_s, span.end_s);
      }
    }
  }
  return problem;
}

constexpr char kPolynomialMethod[] =
    "continuous time on the polynomial paths: Taylor bounds on the motion between samples, "
    "branch and bound to 1e-6";

std::string PolynomialMethod(double rate_hz) {
  return std::string(kPolynomialMethod) + Format(" (%.4g Hz intervals)", rate_hz);
}

}  // namespace

Expected<void> VerifyOptions::Validate() const {
  if (!std::isfinite(sample_rate_hz) || sample_rate_hz <= 0.0 || sample_rate_hz > 100000.0) {
    return MakeError(
        ErrorCode::kInvalidArgument,
        Format("verify: sample_rate_hz = %g must be in (0, 100000] Hz", sample_rate_hz));
  }
  if (!std::isfinite(time_begin_s) || !std::isfinite(time_end_s)) {
    return MakeError(ErrorCode::kInvalidArgument,
                     "verify: time_begin_s and time_end_s must be finite (time_end_s = -1 for "
                     "the whole show)");
  }
  if (!std::isfinite(exact_below_envelopes) || exact_below_envelopes < 1.0 ||
      exact_below_envelopes > 100.0) {
    return MakeError(
        ErrorCode::kInvalidArgument,
        Format("verify: exact_below_envelopes = %g must be in [1, 100]", exact_below_envelopes));
  }
  return {};
}

CertificateLimits LimitsFor(const VehiclePreset& preset) {
  CertificateLimits limits;
  limits.envelope_radius_xy_m = preset.envelope_xy_m;
  limits.envelope_radius_z_m = preset.envelope_z_m;
  limits.max_speed_mps = preset.max_speed_mps;
  limits.max_accel_mps2 = preset.max_accel_mps2;
  limits.geofence_min_m = preset.flight_volume_m.min();
  limits.geofence_min_m.z() -= kGroundContactToleranceM;
  limits.geofence_max_m = preset.flight_volume_m.max();
  return limits;
}

Expected<SafetyCertificate> VerifyShow(const Show& show, const CertificateLimits& limits,
                                       const VerifyOptions& options, const Progress& progress) {
  if (auto ok = show.Validate(); !ok) return tl::unexpected(ok.error().WithContext("verify"));
  std::vector<const PiecewisePolynomial*> paths;
  std::vector<const std::vector<PhaseSpan>*> phases;
  for (const DroneTrack& drone : show.drones) {
    paths.push_back(&drone.path);
    phases.push_back(&drone.phases);
  }
  auto problem = MakeProblem(paths, phases, limits, options);
  if (!problem) return tl::unexpected(problem.error());
  if (auto ok = SetRange(*problem, options, show.duration_s); !ok) {
    return tl::unexpected(ok.error());
  }
  auto cert =
      Verify(std::move(*problem), options, PolynomialMethod(options.sample_rate_hz), progress);
  if (cert) cert->trajectories_hash = TrajectoriesHash(show);
  return cert;
}

Expected<SafetyCertificate> VerifyPaths(const std::vector<PiecewisePolynomial>& paths,
                                        const std::vector<std::vector<PhaseSpan>>& phases,
                                        const CertificateLimits& limits,
                                        const VerifyOptions& options, const Progress& progress) {
  if (!phases.empty() && phases.size() != paths.size()) {
    return MakeError(ErrorCode::kInvalidArgument,
                     "verify: " + std::to_string(phases.size()) + " phase lists for " +
                         std::to_string(paths.size()) + " paths; pass one list per path or none");
  }
  std::vector<const PiecewisePolynomial*> path_ptrs;
  std::vector<const std::vector<PhaseSpan>*> phase_ptrs;
  double end = 0.0;
  for (std::size_t d = 0; d < paths.size(); ++d) {
    path_ptrs.push_back(&paths[d]);
    if (!phases.empty()) phase_ptrs.push_back(&phases[d]);
  }
  auto problem = MakeProblem(path_ptrs, phase_ptrs, limits, options);
  if (!problem) return tl::unexpected(problem.error());
  for (const PiecewisePolynomial& path : paths) end = std::max(end, path.EndTime());
  if (auto ok = SetRange(*problem, options, end); !ok) return tl::unexpected(ok.error());
  auto cert =
      Verify(std::move(*problem), options, PolynomialMethod(options.sample_rate_hz), progress);
  if (cert) {
    Show show;
    for (const PiecewisePolynomial& path : paths) {
      DroneTrack track;
      track.path = path;
      show.drones.push_back(std::move(track));
    }
    cert->trajectories_hash = TrajectoriesHash(show);
  }
  return cert;
}

Expected<SafetyCertificate> VerifySamples(const std::vector<Eigen::Matrix3Xd>& positions,
                                          double t0_s, double dt_s, const CertificateLimits& limits,
                                          const VerifyOptions& options, const Progress& progress) {
  if (positions.size() < 2) {
    return MakeError(ErrorCode::kInvalidArgument, "verify: " + std::to_string(positions.size()) +
                                                      " samples given; at least two are needed");
  }
  if (!std::isfinite(t0_s) || !std::isfinite(dt_s) || dt_s <= 0.0) {
    return MakeError(ErrorCode::kInvalidArgument,
                     Format("verify: the sample times t0 = %g s, dt = %g s must be finite with "
                            "dt > 0",
                            t0_s, dt_s));
  }
  const Eigen::Index n = positions.front().cols();
  for (std::size_t k = 0; k < positions.size(); ++k) {
    if (positions[k].cols() != n || !positions[k].allFinite()) {
      return MakeError(ErrorCode::kInvalidArgument,
                       "verify: sample " + std::to_string(k) + " has " +
                           std::to_string(positions[k].cols()) + " drones (expected " +
                           std::to_string(n) + ") or a non-finite position");
    }
  }
  // Straight segments between samples: degree-1 pieces.
  const std::size_t pieces = positions.size() - 1;
  std::vector<double> breakpoints(pieces + 1);
  for (std::size_t k = 0; k <= pieces; ++k) {
    breakpoints[k] = t0_s + static_cast<double>(k) * dt_s;
  }
  std::vector<PiecewisePolynomial> paths;
  paths.reserve(static_cast<std::size_t>(n));
  for (Eigen::Index d = 0; d < n; ++d) {
    std::vector<double> coefficients(pieces * 3 * 2);
    for (std::size_t k = 0; k < pieces; ++k) {
      for (int axis = 0; axis < 3; ++axis) {
        const double p0 = positions[k](axis, d);
        const double p1 = positions[k + 1](axis, d);
        coefficients[(k * 3 + static_cast<std::size_t>(axis)) * 2] = p0;
        coefficients[(k * 3 + static_cast<std::size_t>(axis)) * 2 + 1] = (p1 - p0) / dt_s;
      }
    }
    paths.emplace_back(1, breakpoints, std::move(coefficients));
  }
  std::vector<const PiecewisePolynomial*> path_ptrs;
  for (const PiecewisePolynomial& path : paths) path_ptrs.push_back(&path);
  auto problem = MakeProblem(path_ptrs, {}, limits, options);
  if (!problem) return tl::unexpected(problem.error());
  if (auto ok = SetRange(*problem, options, breakpoints.back()); !ok) {
    return tl::unexpected(ok.error());
  }
  problem->sampled_accel = SampledAccel{&positions, t0_s, dt_s};
  auto cert = Verify(std::move(*problem), options,
                     "dense samples as straight segments (exact between samples), acceleration "
                     "from second differences",
                     progress);
  if (cert) {
    Show show;
    for (PiecewisePolynomial& path : paths) {
      DroneTrack track;
      track.path = std::move(path);
      show.drones.push_back(std::move(track));
    }
    cert->trajectories_hash = TrajectoriesHash(show);
  }
  return cert;
}

}  // namespace swan::safety
