#include "core/report/flight_metrics.h"

#include <tbb/blocked_range.h>
#include <tbb/parallel_for.h>

#include <algorithm>
#include <array>
#include <atomic>
#include <cmath>
#include <limits>
#include <map>
#include <nanoflann.hpp>
#include <tuple>
#include <utility>

namespace swan::report {
namespace {

constexpr double kInf = std::numeric_limits<double>::infinity();
// Fixed chunking of sums over samples, so that floating-point sums do not depend on scheduling.
constexpr std::size_t kSumChunks = 256;
constexpr int kGoldenIterations = 40;

struct Cloud {
  std::vector<Eigen::Vector3d> points;
  [[nodiscard]] std::size_t kdtree_get_point_count() const { return points.size(); }
  [[nodiscard]] double kdtree_get_pt(std::size_t i, std::size_t dim) const {
    return points[i][static_cast<Eigen::Index>(dim)];
  }
  template <class Box>
  bool kdtree_get_bbox(Box& /*box*/) const {
    return false;
  }
};

using KdTree =
    nanoflann::KDTreeSingleIndexAdaptor<nanoflann::L2_Simple_Adaptor<double, Cloud>, Cloud, 3>;

struct Sample {
  int frame = 0;
  int drone = 0;
};

bool IsAirborne(const DroneTrack& drone, double t) {
  return drone.PhaseAt(t) != FlightPhase::kGround;
}

// Sum over samples [0, n) of `term(i)`, in fixed chunks combined in order.
template <typename Term>
double DeterministicSum(std::size_t n, const Term& term) {
  if (n == 0) return 0.0;
  const std::size_t chunks = std::min(kSumChunks, n);
  std::vector<double> partial(chunks, 0.0);
  tbb::parallel_for(std::size_t{0}, chunks, [&](std::size_t c) {
    const std::size_t begin = n * c / chunks;
    const std::size_t end = n * (c + 1) / chunks;
    double sum = 0.0;
    for (std::size_t i = begin; i < end; ++i) sum += term(i);
    partial[c] = sum;
  });
  double total = 0.0;
  for (double p : partial) total += p;
  return total;
}

double MeanSquaredError(const Show& reference, const FlightLog& log,
                        const std::vector<Sample>& samples, double lag_s) {
  if (samples.empty()) return 0.0;
  const double sum = DeterministicSum(samples.size(), [&](std::size_t i) {
    const Sample& s = samples[i];
    const double t = log.TimeOf(s.frame);
    const Eigen::Vector3d ref =
        reference.drones[static_cast<std::size_t>(s.drone)].path.Evaluate(t - lag_s);
    return (log.Position(s.frame, s.drone) - ref).squaredNorm();
  });
  return sum / static_cast<double>(samples.size());
}

// Serial variant for the lag search, where the parallelism is over candidate shifts.
double MeanSquaredErrorSerial(const Show& reference, const FlightLog& log,
                              const std::vector<Sample>& samples, double lag_s) {
  double sum = 0.0;
  for (const Sample& s : samples) {
    const double t = log.TimeOf(s.frame);
    const Eigen::Vector3d ref =
        reference.drones[static_cast<std::size_t>(s.drone)].path.Evaluate(t - lag_s);
    sum += (log.Position(s.frame, s.drone) - ref).squaredNorm();
  }
  return samples.empty() ? 0.0 : sum / static_cast<double>(samples.size());
}

std::vector<Sample> TrackingSamples(const Show& reference, const FlightLog& log) {
  std::vector<Sample> samples;
  for (int f = 0; f < log.frame_count; ++f) {
    const double t = log.TimeOf(f);
    for (int d = 0; d < log.drone_count; ++d) {
      if (log.Airborne(f, d) && IsAirborne(reference.drones[static_cast<std::size_t>(d)], t)) {
        samples.push_back({f, d});
      }
    }
  }
  return samples;
}

Expected<void> CheckSizes(const Show& reference, const FlightLog& log) {
  if (reference.DroneCount() != log.drone_count) {
    return MakeError(ErrorCode::kInvalidArgument,
                     "the flight log has " + std::to_string(log.drone_count) +
                         " drones but the reference show has " +
                         std::to_string(reference.DroneCount()) +
                         "; simulate the show the report compares against");
  }
  return {};
}

// Nearest-neighbour distances of every point, and the closest pair, in one frame.
struct FrameNeighbours {
  std::vector<double> nn_distance;  // per point; empty with fewer than two points
  MinimumDistance closest{kInf, -1, -1, 0.0};
};

FrameNeighbours Neighbours(const std::vector<Eigen::Vector3d>& points, const std::vector<int>& ids,
                           double time_s) {
  FrameNeighbours out;
  if (points.size() < 2) return out;
  Cloud cloud{points};
  const KdTree tree(3, cloud, nanoflann::KDTreeSingleIndexAdaptorParams(16));
  out.nn_distance.resize(points.size());
  for (std::size_t i = 0; i < points.size(); ++i) {
    std::array<std::uint32_t, 2> index{};
    std::array<double, 2> dist_sq{};
    tree.knnSearch(points[i].data(), 2, index.data(), dist_sq.data());
    // The first hit is normally the point itself; with coincident points take the other one.
    const std::size_t other = index[0] == i ? index[1] : index[0];
    const double d = (points[i] - points[other]).norm();
    out.nn_distance[i] = d;
    const int a = std::min(ids[i], ids[other]);
    const int b = std::max(ids[i], ids[other]);
    if (d < out.closest.distance_m ||
        (d == out.closest.distance_m &&
         std::pair(a, b) < std::pair(out.closest.drone, out.closest.other_drone))) {
      out.closest = {d, a, b, time_s};
    }
  }
  return out;
}

std::vector<Contact> ContactsInFrame(const std::vector<Eigen::Vector3d>& points,
                                     const std::vector<int>& ids, double time_s,
                                     const FootprintParams& footprint) {
  std::vector<Contact> contacts;
  if (points.size() < 2) return contacts;
  Cloud cloud{points};
  const KdTree tree(3, cloud, nanoflann::KDTreeSingleIndexAdaptorParams(16));
  const double reach_xy = 2.0 * footprint.radius_m;
  const double radius_sq = reach_xy * reach_xy + footprint.height_m * footprint.height_m;
  std::vector<std::pair<std::uint32_t, double>> hits;
  for (std::size_t i = 0; i < points.size(); ++i) {
    hits.clear();
    tree.radiusSearch(points[i].data(), radius_sq, hits, nanoflann::SearchParams(32, 0.0f, true));
    for (const auto& [j, dist_sq] : hits) {
      if (j <= i) continue;
      const Eigen::Vector3d d = points[j] - points[i];
      if (d.head<2>().norm() < reach_xy && std::abs(d.z()) < footprint.height_m) {
        contacts.push_back(
            {std::min(ids[i], ids[j]), std::max(ids[i], ids[j]), time_s, std::sqrt(dist_sq)});
      }
    }
  }
  std::sort(contacts.begin(), contacts.end(), [](const Contact& a, const Contact& b) {
    return std::pair(a.drone, a.other_drone) < std::pair(b.drone, b.other_drone);
  });
  return contacts;
}

void FlownPoints(const FlightLog& log, int frame, std::vector<Eigen::Vector3d>& points,
                 std::vector<int>& ids) {
  points.clear();
  ids.clear();
  for (int d = 0; d < log.drone_count; ++d) {
    if (!log.Airborne(frame, d)) continue;
    points.push_back(log.Position(frame, d));
    ids.push_back(d);
  }
}

void ReferencePoints(const Show& reference, double t, std::vector<Eigen::Vector3d>& points,
                     std::vector<int>& ids) {
  points.clear();
  ids.clear();
  for (int d = 0; d < reference.DroneCount(); ++d) {
    const DroneTrack& drone = reference.drones[static_cast<std::size_t>(d)];
    if (!IsAirborne(drone, t)) continue;
    points.push_back(drone.path.Evaluate(t));
    ids.push_back(d);
  }
}

double MinOf(const std::vector<double>& values) {
  return values.empty() ? kInf : *std::min_element(values.begin(), values.end());
}

double Median(std::vector<double>& values) {
  if (values.empty()) return kInf;
  const auto mid = values.begin() + static_cast<std::ptrdiff_t>(values.size() / 2);
  std::nth_element(values.begin(), mid, values.end());
  return *mid;
}

}  // namespace

Expected<LagEstimate> EstimateLag(const Show& reference, const FlightLog& log,
                                  const LagParams& params) {
  if (auto ok = CheckSizes(reference, log); !ok) return tl::unexpected(ok.error());
  if (!(params.step_s > 0.0) || !(params.max_lag_s >= params.min_lag_s)) {
    return MakeError(ErrorCode::kInvalidParams,
                     "the lag search needs step_s > 0 and max_lag_s >= min_lag_s");
  }
  const std::vector<Sample> samples = TrackingSamples(reference, log);
  if (samples.empty()) {
    return MakeError(ErrorCode::kInvalidArgument,
                     "no drone of the flight log is airborne while its reference is: there is "
                     "nothing to compare");
  }
  std::vector<Sample> search;
  const std::size_t limit = static_cast<std::size_t>(std::max(params.max_search_samples, 1));
  if (samples.size() <= limit) {
    search = samples;
  } else {
    for (std::size_t k = 0; k < limit; ++k) search.push_back(samples[k * samples.size() / limit]);
  }
  const int grid =
      static_cast<int>(std::floor((params.max_lag_s - params.min_lag_s) / params.step_s)) + 1;
  std::vector<double> cost(static_cast<std::size_t>(grid));
  tbb::parallel_for(0, grid, [&](int k) {
    cost[static_cast<std::size_t>(k)] =
        MeanSquaredErrorSerial(reference, log, search, params.min_lag_s + k * params.step_s);
  });
  const auto best = static_cast<int>(std::min_element(cost.begin(), cost.end()) - cost.begin());
  // Golden-section refinement of the least-squares shift around the best grid point.
  double lo = std::max(params.min_lag_s, params.min_lag_s + (best - 1) * params.step_s);
  double hi = std::min(params.max_lag_s, params.min_lag_s + (best + 1) * params.step_s);
  const double ratio = (std::sqrt(5.0) - 1.0) / 2.0;
  double x1 = hi - ratio * (hi - lo);
  double x2 = lo + ratio * (hi - lo);
  double f1 = MeanSquaredErrorSerial(reference, log, search, x1);
  double f2 = MeanSquaredErrorSerial(reference, log, search, x2);
  for (int i = 0; i < kGoldenIterations; ++i) {
    if (f1 < f2) {
      hi = x2;
      x2 = x1;
      f2 = f1;
      x1 = hi - ratio * (hi - lo);
      f1 = MeanSquaredErrorSerial(reference, log, search, x1);
    } else {
      lo = x1;
      x1 = x2;
      f1 = f2;
      x2 = lo + ratio * (hi - lo);
      f2 = MeanSquaredErrorSerial(reference, log, search, x2);
    }
  }
  LagEstimate estimate;
  estimate.lag_s = 0.5 * (lo + hi);
  estimate.samples = static_cast<int>(samples.size());
  estimate.rmse_m = std::sqrt(MeanSquaredError(reference, log, samples, 0.0));
  estimate.adjusted_rmse_m = std::sqrt(MeanSquaredError(reference, log, samples, estimate.lag_s));
  return estimate;
}

std::vector<Contact> FindContacts(const FlightLog& log, const FootprintParams& footprint) {
  std::vector<std::vector<Contact>> per_frame(static_cast<std::size_t>(log.frame_count));
  tbb::parallel_for(0, log.frame_count, [&](int f) {
    std::vector<Eigen::Vector3d> points;
    std::vector<int> ids;
    FlownPoints(log, f, points, ids);
    per_frame[static_cast<std::size_t>(f)] = ContactsInFrame(points, ids, log.TimeOf(f), footprint);
  });
  std::vector<Contact> all;
  for (auto& frame : per_frame) all.insert(all.end(), frame.begin(), frame.end());
  return all;
}

Expected<FlightMetrics> ComputeFlightMetrics(const Show& reference, const FlightLog& log,
                                             const FlightMetricsParams& params,
                                             const Progress& progress) {
  if (auto ok = CheckSizes(reference, log); !ok) return tl::unexpected(ok.error());
  if (log.frame_count == 0) {
    return MakeError(ErrorCode::kInvalidArgument, "the flight log has no frames");
  }
  FlightMetrics metrics;
  metrics.drone_count = log.drone_count;
  metrics.frame_count = log.frame_count;

  // Mean reference speed over every airborne reference sample.
  {
    std::vector<double> speed_sum(static_cast<std::size_t>(log.frame_count), 0.0);
    std::vector<int> speed_count(static_cast<std::size_t>(log.frame_count), 0);
    tbb::parallel_for(0, log.frame_count, [&](int f) {
      const double t = log.TimeOf(f);
      for (const DroneTrack& drone : reference.drones) {
        if (!IsAirborne(drone, t)) continue;
        speed_sum[static_cast<std::size_t>(f)] += drone.path.Evaluate(t, 1).norm();
        ++speed_count[static_cast<std::size_t>(f)];
      }
    });
    double sum = 0.0;
    long count = 0;
    for (int f = 0; f < log.frame_count; ++f) {
      sum += speed_sum[static_cast<std::size_t>(f)];
      count += speed_count[static_cast<std::size_t>(f)];
    }
    metrics.mean_reference_speed_mps = count > 0 ? sum / static_cast<double>(count) : 0.0;
  }
  progress.Report(0.1, "reference speed");

  auto lag = EstimateLag(reference, log, params.lag);
  if (lag) {
    metrics.lag = *lag;
  } else if (lag.error().code != ErrorCode::kInvalidArgument) {
    return tl::unexpected(lag.error());
  }
  progress.Report(0.4, "lag");
  if (progress.IsCancelled()) return MakeError(ErrorCode::kCancelled, "the report was cancelled");

  struct FrameResult {
    FrameNeighbours flown, reference;
    double normalised_flown = kInf;
    double normalised_reference = kInf;
    std::vector<Contact> contacts;
  };
  std::vector<FrameResult> frames(static_cast<std::size_t>(log.frame_count));
  const Eigen::Vector3d inverse_envelope(1.0 / params.envelope_xy_m, 1.0 / params.envelope_xy_m,
                                         1.0 / params.envelope_z_m);
  std::atomic<bool> cancelled{false};
  tbb::parallel_for(tbb::blocked_range<int>(0, log.frame_count),
                    [&](const tbb::blocked_range<int>& r) {
                      std::vector<Eigen::Vector3d> points;
                      std::vector<int> ids;
                      for (int f = r.begin(); f != r.end(); ++f) {
                        if (progress.IsCancelled()) {
                          cancelled = true;
                          return;
                        }
                        FrameResult& out = frames[static_cast<std::size_t>(f)];
                        const double t = log.TimeOf(f);
                        FlownPoints(log, f, points, ids);
                        out.flown = Neighbours(points, ids, t);
                        out.contacts = ContactsInFrame(points, ids, t, params.footprint);
                        for (auto& p : points) p = p.cwiseProduct(inverse_envelope);
                        out.normalised_flown = MinOf(Neighbours(points, ids, t).nn_distance);
                        ReferencePoints(reference, t, points, ids);
                        out.reference = Neighbours(points, ids, t);
                        for (auto& p : points) p = p.cwiseProduct(inverse_envelope);
                        out.normalised_reference = MinOf(Neighbours(points, ids, t).nn_distance);
                      }
                    });
  if (cancelled || progress.IsCancelled()) {
    return MakeError(ErrorCode::kCancelled, "the report was cancelled");
  }
  progress.Report(0.9, "distances");

  metrics.min_distance_flown = {kInf, -1, -1, 0.0};
  metrics.min_distance_reference = {kInf, -1, -1, 0.0};
  metrics.min_normalised_distance_flown = kInf;
  metrics.min_normalised_distance_reference = kInf;
  std::vector<double> nn_flown;
  std::vector<double> nn_reference;
  std::map<std::pair<int, int>, Contact> pairs;
  for (const FrameResult& fr : frames) {
    if (fr.flown.closest.distance_m < metrics.min_distance_flown.distance_m) {
      metrics.min_distance_flown = fr.flown.closest;
    }
    if (fr.reference.closest.distance_m < metrics.min_distance_reference.distance_m) {
      metrics.min_distance_reference = fr.reference.closest;
    }
    metrics.min_normalised_distance_flown =
        std::min(metrics.min_normalised_distance_flown, fr.normalised_flown);
    metrics.min_normalised_distance_reference =
        std::min(metrics.min_normalised_distance_reference, fr.normalised_reference);
    nn_flown.insert(nn_flown.end(), fr.flown.nn_distance.begin(), fr.flown.nn_distance.end());
    nn_reference.insert(nn_reference.end(), fr.reference.nn_distance.begin(),
                        fr.reference.nn_distance.end());
    for (const Contact& c : fr.contacts) {
      ++metrics.contact_count;
      auto [it, inserted] = pairs.try_emplace({c.drone, c.other_drone}, c);
      if (!inserted) {
        ++it->second.samples;
        it->second.distance_m = std::min(it->second.distance_m, c.distance_m);
      }
    }
  }
  metrics.contact_pairs = static_cast<int>(pairs.size());
  for (const auto& [pair, contact] : pairs) metrics.contacts.push_back(contact);
  std::sort(metrics.contacts.begin(), metrics.contacts.end(),
            [](const Contact& a, const Contact& b) {
              return std::tuple(a.time_s, a.drone, a.other_drone) <
                     std::tuple(b.time_s, b.drone, b.other_drone);
            });
  if (static_cast<int>(metrics.contacts.size()) > params.max_listed_contacts) {
    metrics.contacts.resize(static_cast<std::size_t>(std::max(params.max_listed_contacts, 0)));
  }
  metrics.median_nn_distance_flown_m = Median(nn_flown);
  metrics.median_nn_distance_reference_m = Median(nn_reference);

  const int bins = std::max(1, std::min(params.figure3_points, log.frame_count));
  const double duration = reference.duration_s > 0.0 ? reference.duration_s : 1.0;
  for (int b = 0; b < bins; ++b) {
    const int begin = static_cast<int>(static_cast<long>(log.frame_count) * b / bins);
    const int end = static_cast<int>(static_cast<long>(log.frame_count) * (b + 1) / bins);
    Figure3Point point{0.0, kInf, kInf};
    for (int f = begin; f < end; ++f) {
      point.flown = std::min(point.flown, frames[static_cast<std::size_t>(f)].normalised_flown);
      point.reference =
          std::min(point.reference, frames[static_cast<std::size_t>(f)].normalised_reference);
    }
    point.normalised_time =
        0.5 * (log.TimeOf(begin) + log.TimeOf(std::max(begin, end - 1))) / duration;
    metrics.figure3.push_back(point);
  }
  progress.Report(1.0, "flight metrics");
  return metrics;
}

}  // namespace swan::report
