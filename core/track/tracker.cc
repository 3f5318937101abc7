#include "core/track/tracker.h"

#include <tbb/blocked_range.h>
#include <tbb/parallel_for.h>

#include <algorithm>
#include <array>
#include <chrono>
#include <cmath>
#include <initializer_list>
#include <opencv2/core.hpp>
#include <set>
#include <string>
#include <tuple>

#include "core/common/rng.h"

namespace swan::track {
namespace {

using Clock = std::chrono::steady_clock;

double Seconds(Clock::time_point since) {
  return std::chrono::duration<double>(Clock::now() - since).count();
}

// The authors' OPTIMIZED_DRONE_PARAMS (swan-reference-implementation.md section 1.5).
struct TunedRow {
  int drones;
  double track_weight;
  double repel_weight;
  double boundary_weight;
  double repel_radius_factor;
  double boundary_margin_px;
  double crowd_factor;
  double coverage_factor;
};
constexpr std::array<TunedRow, 5> kTunedTable = {{
    {50, 0.8, 0.22590, 0.56706, 1.36317, 20.0, 0.41475, 1.11241},
    {250, 0.8, 0.30563, 0.42561, 1.5, 10.623, 0.2, 1.10613},
    {500, 0.8, 0.37406, 0.42250, 1.5, 9.576, 0.2, 1.17136},
    {1000, 1.02149, 0.32873, 0.27175, 1.5, 9.010, 0.2, 1.16490},
    {2000, 0.82433, 0.40348, 0.68289, 1.5, 3.372, 0.29224, 1.38238},
}};

const TunedRow& NearestRow(int drones) {
  const TunedRow* best = kTunedTable.data();
  for (const TunedRow& row : kTunedTable) {
    if (std::abs(row.drones - drones) < std::abs(best->drones - drones)) best = &row;
  }
  return *best;
}

Expected<void> CheckTuned(double value, const char* name, double max) {
  if (value == kTuned || (value >= 0.0 && value <= max)) return {};
  return MakeError(ErrorCode::kInvalidParams,
                   std::string("track.") + name + " = " + std::to_string(value) +
                       " must be -1 (tuned) or in [0, " + std::to_string(max) + "]");
}

// Pixel offsets of a disk, for the colour average.
std::vector<cv::Point> DiskOffsets(double radius) {
  std::vector<cv::Point> out;
  const int r = static_cast<int>(std::ceil(radius));
  for (int dy = -r; dy <= r; ++dy) {
    for (int dx = -r; dx <= r; ++dx) {
      if (dx * dx + dy * dy <= radius * radius) out.emplace_back(dx, dy);
    }
  }
  if (out.empty()) out.emplace_back(0, 0);
  return out;
}

// The average BGR of the subject pixels in the disk around p, as RGB; the pixel under p when the
// disk holds no subject pixel.
std::array<std::uint8_t, 3> DiskColour(const cv::Mat& bgr, const cv::Mat& mask, const Point& p,
                                       const std::vector<cv::Point>& disk) {
  const int cx = std::clamp(static_cast<int>(std::floor(p.x())), 0, bgr.cols - 1);
  const int cy = std::clamp(static_cast<int>(std::floor(p.y())), 0, bgr.rows - 1);
  int sum[3] = {0, 0, 0};
  int count = 0;
  for (const cv::Point& o : disk) {
    const int x = cx + o.x;
    const int y = cy + o.y;
    if (x < 0 || y < 0 || x >= bgr.cols || y >= bgr.rows) continue;
    if (mask.at<std::uint8_t>(y, x) == 0) continue;
    const cv::Vec3b& c = bgr.at<cv::Vec3b>(y, x);
    sum[0] += c[0];
    sum[1] += c[1];
    sum[2] += c[2];
    ++count;
  }
  if (count == 0) {
    const cv::Vec3b& c = bgr.at<cv::Vec3b>(cy, cx);
    return {c[2], c[1], c[0]};
  }
  const auto avg = [count](int s) {
    return static_cast<std::uint8_t>(std::clamp((s + count / 2) / count, 0, 255));
  };
  return {avg(sum[2]), avg(sum[1]), avg(sum[0])};
}

std::vector<std::array<std::uint8_t, 3>> Colours(const cv::Mat& bgr, const cv::Mat& mask,
                                                 const Points& points,
                                                 const std::vector<cv::Point>& disk) {
  std::vector<std::array<std::uint8_t, 3>> out(points.size());
  tbb::parallel_for(tbb::blocked_range<std::size_t>(0, points.size()),
                    [&](const tbb::blocked_range<std::size_t>& r) {
                      for (std::size_t i = r.begin(); i != r.end(); ++i) {
                        out[i] = DiskColour(bgr, mask, points[i], disk);
                      }
                    });
  return out;
}

// What both trackers share: checks, areas, K(t), l_rho and the initial CVT.
struct Setup {
  TrackParams params;
  std::vector<int> areas;
  int max_area = 0;
  std::vector<int> target;
  double l_rho = 0.0;
  Points initial;
};

Expected<Setup> Prepare(const Video& video, const MaskSequence& masks, const TrackParams& input) {
  if (auto ok = input.Validate(); !ok) return tl::unexpected<Error>(ok.error());
  if (input.max_points <= 0) {
    return MakeError(ErrorCode::kInvalidParams,
                     "track.max_points = " + std::to_string(input.max_points) +
                         " must be positive (the number of drones)");
  }
  if (video.FrameCount() == 0) {
    return MakeError(ErrorCode::kInvalidArgument, "the video to track has no frames");
  }
  if (masks.Width() != video.Width() || masks.Height() != video.Height() ||
      masks.FrameCount() != video.FrameCount()) {
    return MakeError(ErrorCode::kInvalidArgument,
                     "the masks (" + std::to_string(masks.Width()) + "x" +
                         std::to_string(masks.Height()) + ", " +
                         std::to_string(masks.FrameCount()) + " frames) do not match the video (" +
                         std::to_string(video.Width()) + "x" + std::to_string(video.Height()) +
                         ", " + std::to_string(video.FrameCount()) +
                         " frames); re-run the segment stage on this video");
  }
  Setup s;
  s.params = ResolveTunedParams(input, input.max_points, video.Width());
  const int frames = video.FrameCount();
  s.areas.resize(static_cast<std::size_t>(frames));
  int largest = 0;
  for (int f = 0; f < frames; ++f) {
    s.areas[static_cast<std::size_t>(f)] = masks.Area(f);
    if (s.areas[static_cast<std::size_t>(f)] > s.max_area) {
      s.max_area = s.areas[static_cast<std::size_t>(f)];
      largest = f;
    }
  }
  if (s.max_area == 0) {
    return MakeError(ErrorCode::kInvalidArgument,
                     "every segmentation mask is empty, so there is nothing to track; check the "
                     "segment stage's output (e.g. its prompt or threshold)");
  }
  s.target.resize(static_cast<std::size_t>(frames));
  for (int f = 0; f < frames; ++f) {
    // Eq. 4, in integer arithmetic so that A(t) = A_max gives exactly K_max.
    const std::int64_t num =
        static_cast<std::int64_t>(s.params.max_points) * s.areas[static_cast<std::size_t>(f)];
    s.target[static_cast<std::size_t>(f)] = static_cast<int>((num + s.max_area - 1) / s.max_area);
  }
  KMeansOptions kmeans;
  kmeans.max_iterations = s.params.kmeans_iterations;
  const auto seed = static_cast<std::uint64_t>(s.params.seed);
  const Points reference =
      CvtSample(masks.Frame(largest), s.params.max_points, Rng(seed).Stream(1).NextU64(),
                s.params.kmeans_samples_per_point, kmeans);
  s.l_rho = MeanNearestNeighbourDistance(reference);
  if (s.l_rho <= 0.0) s.l_rho = std::sqrt(static_cast<double>(s.max_area));
  s.initial = CvtSample(masks.Frame(0), s.target[0], Rng(seed).Stream(2).NextU64(),
                        s.params.kmeans_samples_per_point, kmeans);
  return s;
}

void FillStats(const Setup& s, TrackStats& stats) {
  stats.resolved = s.params;
  stats.l_rho_px = s.l_rho;
  stats.d_crowd_px = s.params.crowd_factor * s.l_rho;
  stats.d_cov_px = s.params.coverage_factor * s.l_rho;
  stats.r_repel_px = s.params.repel_radius_factor * s.l_rho;
  stats.target_count = s.target;
}

// Logical drone slots: the lowest free one is handed out; freed slots are reused.
class SlotPool {
 public:
  explicit SlotPool(int count) {
    for (int i = 0; i < count; ++i) free_.insert(i);
  }
  int Take() {
    if (free_.empty()) return -1;
    const int slot = *free_.begin();
    free_.erase(free_.begin());
    return slot;
  }
  void Release(int slot) {
    if (slot >= 0) free_.insert(slot);
  }

 private:
  std::set<int> free_;
};

}  // namespace

Expected<void> TrackParams::Validate() const {
  if (max_points < 0 || max_points > 1000000) {
    return MakeError(ErrorCode::kInvalidParams, "track.max_points = " + std::to_string(max_points) +
                                                    " must be in [0, 1000000]");
  }
  if (horizon_frames < 2 || horizon_frames > 64) {
    return MakeError(ErrorCode::kInvalidParams,
                     "track.horizon_frames = " + std::to_string(horizon_frames) +
                         " must be in [2, 64] (2: one new frame per outer iteration)");
  }
  const std::initializer_list<std::tuple<double, const char*, double>> tuned = {
      {track_weight, "track_weight", 10.0},
      {repel_weight, "repel_weight", 10.0},
      {boundary_weight, "boundary_weight", 10.0},
      {repel_radius_factor, "repel_radius_factor", 10.0},
      {boundary_margin_px, "boundary_margin_px", 1000.0},
      {crowd_factor, "crowd_factor", 10.0},
      {coverage_factor, "coverage_factor", 10.0}};
  for (const auto& [value, name, max] : tuned) {
    if (auto ok = CheckTuned(value, name, max); !ok) return ok;
  }
  if (!(outlier_margin_px >= 0.0) || !(force_time > 0.0) || force_substeps < 1 ||
      crowd_substeps < 0 || kmeans_samples_per_point < 0 || kmeans_iterations < 1 ||
      insertion_kmeans_iterations < 0 || !(colour_radius_factor >= 0.0)) {
    return MakeError(ErrorCode::kInvalidParams,
                     "track: outlier_margin_px, colour_radius_factor must be >= 0, force_time > 0, "
                     "force_substeps and kmeans_iterations >= 1, the other counts >= 0");
  }
  // The explicit Euler steps of the repulsion and boundary terms are stable while w * dt < 2
  // for the stiffest of them; a few neighbours add up, so keep a margin.
  return flow.Validate();
}

TrackParams ResolveTunedParams(const TrackParams& params, int max_points, int width_px) {
  TrackParams out = params;
  const TunedRow& row = NearestRow(max_points);
  const auto fill = [](double& field, double tuned) {
    if (field == kTuned) field = tuned;
  };
  fill(out.track_weight, row.track_weight);
  fill(out.repel_weight, row.repel_weight);
  fill(out.boundary_weight, row.boundary_weight);
  fill(out.repel_radius_factor, row.repel_radius_factor);
  fill(out.boundary_margin_px, row.boundary_margin_px * width_px / kTunedWidthPx);
  fill(out.crowd_factor, row.crowd_factor);
  fill(out.coverage_factor, row.coverage_factor);
  return out;
}

Expected<TrackResult> TrackPoints(const Video& video, const MaskSequence& masks,
                                  const TrackParams& input, const Progress& progress) {
  auto estimator = MakeFlowEstimator(video, input.flow);
  if (!estimator) return tl::unexpected<Error>(estimator.error());
  return TrackPoints(video, masks, input, **estimator, progress);
}

Expected<TrackResult> TrackPoints(const Video& video, const MaskSequence& masks,
                                  const TrackParams& input, FlowEstimator& flow,
                                  const Progress& progress) {
  const auto start = Clock::now();
  auto setup = Prepare(video, masks, input);
  if (!setup) return tl::unexpected<Error>(setup.error());
  const Setup& s = *setup;
  const TrackParams& p = s.params;
  TrackResult result;
  TrackStats& stats = result.stats;
  FillStats(s, stats);
  stats.timings.init_s = Seconds(start);

  const int frames = video.FrameCount();
  const auto d_crowd = static_cast<float>(stats.d_crowd_px);
  const auto d_cov = static_cast<float>(stats.d_cov_px);
  const auto r_repel = static_cast<float>(stats.r_repel_px);
  const auto margin = static_cast<float>(p.boundary_margin_px);
  const auto d_outlier = static_cast<float>(p.outlier_margin_px);
  const std::vector<cv::Point> disk = DiskOffsets(p.colour_radius_factor * s.l_rho);
  const Rng seeds(static_cast<std::uint64_t>(p.seed));

  TrackSet& tracks = result.tracks;
  tracks.width = video.Width();
  tracks.height = video.Height();
  tracks.fps = video.Fps();
  tracks.frame_count = frames;
  SlotPool slots(p.max_points);

  // The active set P(t): positions X(t) and the segment each point extends.
  Points x;
  std::vector<int> segment_of;
  const auto start_segments = [&](const Points& new_points, int frame) {
    const auto t0 = Clock::now();
    const auto colours = Colours(video.Frame(frame), masks.Frame(frame), new_points, disk);
    stats.timings.colour_s += Seconds(t0);
    for (std::size_t i = 0; i < new_points.size(); ++i) {
      TrackSegment seg;
      seg.slot = slots.Take();
      seg.start_frame = frame;
      seg.positions_px.push_back(new_points[i]);
      seg.colours_rgb.push_back(colours[i]);
      segment_of.push_back(static_cast<int>(tracks.segments.size()));
      tracks.segments.push_back(std::move(seg));
      x.push_back(new_points[i]);
    }
  };
  start_segments(s.initial, 0);
  stats.active_count.assign(static_cast<std::size_t>(frames), 0);
  stats.active_count[0] = static_cast<int>(x.size());

  const int advance = p.horizon_frames - 1;
  const int steps = p.force_substeps;
  const double dt = p.force_time / steps;
  const auto spring_decay = static_cast<float>(std::exp(-p.track_weight * dt));
  const auto step_repel = static_cast<float>(dt * p.repel_weight);
  const auto step_bound = static_cast<float>(dt * p.boundary_weight);
  double lag_sum = 0.0;
  std::int64_t lag_count = 0;
  KMeansOptions insertion_kmeans;
  insertion_kmeans.max_iterations = p.insertion_kmeans_iterations;

  int t = 0;
  while (t < frames - 1) {
    if (progress.IsCancelled()) return MakeError(ErrorCode::kCancelled, "tracking was cancelled");
    const int horizon = std::min(advance, frames - 1 - t);
    // Line 4: psi_T predicts the raw trajectories X_hat from X(t) over the horizon.
    auto t0 = Clock::now();
    std::vector<Points> predicted(static_cast<std::size_t>(horizon));
    // The first horizon step at which psi_T flags each point occluded (horizon: never).
    std::vector<int> occluded_at(x.size(), horizon);
    Points chain = x;
    for (int k = 0; k < horizon; ++k) {
      auto moved = flow.Advance(t + k, chain);
      if (!moved) return tl::unexpected<Error>(moved.error());
      for (std::size_t i = 0; i < chain.size(); ++i) {
        chain[i] = (*moved)[i].position;
        if ((*moved)[i].occluded) occluded_at[i] = std::min(occluded_at[i], k);
      }
      predicted[static_cast<std::size_t>(k)] = chain;
    }
    stats.timings.flow_s += Seconds(t0);

    // Lines 5-12, with points indexed as in X(t) for the whole horizon; `alive` marks P(tau).
    std::vector<char> alive(x.size(), 1);
    for (int k = 0; k < horizon; ++k) {
      const int next = t + k + 1;
      const Points& target = predicted[static_cast<std::size_t>(k)];
      t0 = Clock::now();
      const SignedDistanceField field = ComputeSignedDistance(masks.Frame(next));
      stats.timings.culling_s += Seconds(t0);

      std::vector<std::size_t> ids;
      for (std::size_t i = 0; i < x.size(); ++i) {
        if (alive[i] != 0) ids.push_back(i);
      }
      Points previous(ids.size());
      Points current(ids.size());
      Points goal(ids.size());
      for (std::size_t a = 0; a < ids.size(); ++a) {
        previous[a] = x[ids[a]];
        goal[a] = target[ids[a]];
        current[a] = p.force_from_target ? goal[a] : x[ids[a]];
      }
      // Line 6: eq. 5 integrated over force_time.
      t0 = Clock::now();
      Points updated(ids.size());
      for (int step = 0; step < steps; ++step) {
        const PointIndex index(current);
        tbb::parallel_for(tbb::blocked_range<std::size_t>(0, current.size()),
                          [&](const tbb::blocked_range<std::size_t>& r) {
                            std::vector<int> near;
                            for (std::size_t a = r.begin(); a != r.end(); ++a) {
                              const Point xi = current[a];
                              Point repel = Point::Zero();
                              index.Within(xi, r_repel, near);
                              for (int j : near) {
                                if (static_cast<std::size_t>(j) == a) continue;
                                const Point diff = xi - current[static_cast<std::size_t>(j)];
                                const float d = diff.norm();
                                if (d > 1e-6F) repel += (r_repel - d) / d * diff;
                              }
                              Point bound = Point::Zero();
                              const float sd = SampleBilinear(field.sdf, xi);
                              if (sd < margin) {
                                const Point g(SampleBilinear(field.grad_x, xi),
                                              SampleBilinear(field.grad_y, xi));
                                const float gn = g.norm();
                                if (gn > 1e-6F) bound = (margin - sd) / gn * g;
                              }
                              const Point moved = xi + step_repel * repel + step_bound * bound;
                              // The spring w_track (x_hat - x), integrated exactly over dt.
                              updated[a] = goal[a] + spring_decay * (moved - goal[a]);
                            }
                          });
        std::swap(current, updated);
      }
      for (std::size_t a = 0; a < ids.size(); ++a) {
        const Point predicted_step = goal[a] - previous[a];
        const float n2 = predicted_step.squaredNorm();
        if (n2 > 0.25F) {
          lag_sum += 1.0 - predicted_step.dot(current[a] - previous[a]) / n2;
          ++lag_count;
        }
      }
      stats.timings.forces_s += Seconds(t0);

      // Lines 7-9: overcrowded (eq. 7, at the new frame and interpolated sub-steps), outliers
      // (eq. 6) and occluded points.
      t0 = Clock::now();
      std::vector<Points> configurations;
      configurations.push_back(current);
      for (int sub = 1; sub <= p.crowd_substeps; ++sub) {
        const float alpha = static_cast<float>(sub) / static_cast<float>(p.crowd_substeps + 1);
        Points mid(ids.size());
        for (std::size_t a = 0; a < ids.size(); ++a) {
          mid[a] = previous[a] + alpha * (current[a] - previous[a]);
        }
        configurations.push_back(std::move(mid));
      }
      const std::vector<int> crowd = OvercrowdedPoints(
          configurations, d_crowd, seeds.Stream(1000 + static_cast<std::uint64_t>(next)).NextU64());
      std::vector<char> culled(ids.size(), 0);
      for (int a : crowd) culled[static_cast<std::size_t>(a)] = 1;
      stats.culled_crowd += static_cast<std::int64_t>(crowd.size());
      for (std::size_t a = 0; a < ids.size(); ++a) {
        if (culled[a] != 0) continue;
        if (SampleBilinear(field.sdf, current[a]) < -d_outlier) {
          culled[a] = 1;
          ++stats.culled_outlier;
        } else if (p.cull_occluded && occluded_at[ids[a]] <= k) {
          culled[a] = 1;
          ++stats.culled_occluded;
        }
      }
      stats.timings.culling_s += Seconds(t0);

      // Lines 10-12: culled segments end at frame `next - 1`; the others extend to `next`.
      Points survivors;
      std::vector<std::size_t> survivor_ids;
      for (std::size_t a = 0; a < ids.size(); ++a) {
        const std::size_t i = ids[a];
        if (culled[a] != 0) {
          alive[i] = 0;
          slots.Release(tracks.segments[static_cast<std::size_t>(segment_of[i])].slot);
        } else {
          x[i] = current[a];
          survivors.push_back(current[a]);
          survivor_ids.push_back(i);
        }
      }
      t0 = Clock::now();
      const auto colours = Colours(video.Frame(next), masks.Frame(next), survivors, disk);
      stats.timings.colour_s += Seconds(t0);
      for (std::size_t b = 0; b < survivor_ids.size(); ++b) {
        TrackSegment& seg = tracks.segments[static_cast<std::size_t>(segment_of[survivor_ids[b]])];
        seg.positions_px.push_back(survivors[b]);
        seg.colours_rgb.push_back(colours[b]);
      }
      stats.active_count[static_cast<std::size_t>(next)] = static_cast<int>(survivors.size());
    }

    // Compact P to the survivors.
    {
      Points kept;
      std::vector<int> kept_segments;
      for (std::size_t i = 0; i < x.size(); ++i) {
        if (alive[i] != 0) {
          kept.push_back(x[i]);
          kept_segments.push_back(segment_of[i]);
        }
      }
      x = std::move(kept);
      segment_of = std::move(kept_segments);
    }
    t += horizon;

    // Lines 13-16: refill the deficit for the next horizon (eq. 8, then constrained K-means).
    const int deficit = s.target[static_cast<std::size_t>(t)] - static_cast<int>(x.size());
    if (deficit > 0) {
      t0 = Clock::now();
      const cv::Mat mask = masks.Frame(t);
      Points fresh = FurthestPointInsertion(mask, x, deficit, d_cov);
      if (!fresh.empty() && p.insertion_kmeans_iterations > 0) {
        const int area = s.areas[static_cast<std::size_t>(t)];
        const Points samples = MaskSamples(
            mask,
            SampleStride(area, s.target[static_cast<std::size_t>(t)], p.kmeans_samples_per_point));
        const PointIndex sample_index(samples);
        Points centroids = x;
        std::vector<char> fixed(x.size(), 1);
        centroids.insert(centroids.end(), fresh.begin(), fresh.end());
        fixed.resize(centroids.size(), 0);
        // A new point's Voronoi cell lies within about 2 d_cov of it: it was placed where the
        // nearest point was more than d_cov away, and the gap around it is then filled.
        LocalKMeans(samples, sample_index, centroids, fixed, 2.0F * d_cov, insertion_kmeans);
        fresh.assign(centroids.begin() + static_cast<std::ptrdiff_t>(x.size()), centroids.end());
      }
      stats.inserted += static_cast<std::int64_t>(fresh.size());
      stats.timings.insertion_s += Seconds(t0);
      start_segments(fresh, t);
      stats.active_count[static_cast<std::size_t>(t)] = static_cast<int>(x.size());
    }
    progress.Report(static_cast<double>(t) / std::max(1, frames - 1), "tracking");
  }
  stats.tracking_lag = lag_count > 0 ? lag_sum / static_cast<double>(lag_count) : 0.0;
  stats.timings.total_s = Seconds(start);
  if (auto ok = tracks.Validate(); !ok) {
    return MakeError(ErrorCode::kInternal,
                     "the tracker produced an invalid track set: " + ok.error().message);
  }
  return result;
}

Expected<TrackResult> TrackPersistent(const Video& video, const MaskSequence& masks,
                                      const TrackParams& input, const Progress& progress) {
  auto estimator = MakeFlowEstimator(video, input.flow);
  if (!estimator) return tl::unexpected<Error>(estimator.error());
  return TrackPersistent(video, masks, input, **estimator, progress);
}

Expected<TrackResult> TrackPersistent(const Video& video, const MaskSequence& masks,
                                      const TrackParams& input, FlowEstimator& flow,
                                      const Progress& progress) {
  const auto start = Clock::now();
  auto setup = Prepare(video, masks, input);
  if (!setup) return tl::unexpected<Error>(setup.error());
  const Setup& s = *setup;
  TrackResult result;
  FillStats(s, result.stats);
  result.stats.timings.init_s = Seconds(start);
  const int frames = video.FrameCount();
  const std::vector<cv::Point> disk = DiskOffsets(s.params.colour_radius_factor * s.l_rho);

  TrackSet& tracks = result.tracks;
  tracks.width = video.Width();
  tracks.height = video.Height();
  tracks.fps = video.Fps();
  tracks.frame_count = frames;
  // Points are placed once, on the first frame that shows the subject (frame 0 unless the
  // subject enters later, as the breaching whale does).
  int first = 0;
  while (first + 1 < frames && s.areas[static_cast<std::size_t>(first)] == 0) ++first;
  KMeansOptions kmeans;
  kmeans.max_iterations = s.params.kmeans_iterations;
  Points x = first == 0
                 ? s.initial
                 : CvtSample(masks.Frame(first), s.target[static_cast<std::size_t>(first)],
                             Rng(static_cast<std::uint64_t>(s.params.seed)).Stream(2).NextU64(),
                             s.params.kmeans_samples_per_point, kmeans);
  tracks.segments.resize(x.size());
  const auto record = [&](int frame) {
    const auto colours = Colours(video.Frame(frame), masks.Frame(frame), x, disk);
    for (std::size_t i = 0; i < x.size(); ++i) {
      tracks.segments[i].positions_px.push_back(x[i]);
      tracks.segments[i].colours_rgb.push_back(colours[i]);
    }
  };
  for (std::size_t i = 0; i < x.size(); ++i) {
    tracks.segments[i].slot = static_cast<int>(i);
    tracks.segments[i].start_frame = first;
  }
  record(first);
  result.stats.active_count.assign(static_cast<std::size_t>(frames), 0);
  for (int f = first; f < frames; ++f) {
    result.stats.active_count[static_cast<std::size_t>(f)] = static_cast<int>(x.size());
  }
  for (int f = first; f + 1 < frames; ++f) {
    if (progress.IsCancelled()) return MakeError(ErrorCode::kCancelled, "tracking was cancelled");
    const auto t0 = Clock::now();
    auto moved = flow.Advance(f, x);
    if (!moved) return tl::unexpected<Error>(moved.error());
    for (std::size_t i = 0; i < x.size(); ++i) x[i] = (*moved)[i].position;
    result.stats.timings.flow_s += Seconds(t0);
    record(f + 1);
    progress.Report(static_cast<double>(f + 1) / std::max(1, frames - 1), "tracking (baseline)");
  }
  result.stats.timings.total_s = Seconds(start);
  return result;
}

const ParamTable<TrackParams>& TrackParamTable() {
  static const auto flow_table =
      ParamTable<FlowParams>("track")
          .Enum("method", &FlowParams::method,
                {{FlowMethod::kDis, "dis"},
                 {FlowMethod::kPyrLk, "pyrlk"},
                 {FlowMethod::kRlof, "rlof"}},
                "psi_T: dense DIS flow, sparse pyramidal Lucas-Kanade or sparse RLOF")
          .Enum("dis_preset", &FlowParams::dis_preset,
                {{DisPreset::kUltrafast, DisPresetName(DisPreset::kUltrafast)},
                 {DisPreset::kFast, DisPresetName(DisPreset::kFast)},
                 {DisPreset::kMedium, DisPresetName(DisPreset::kMedium)},
                 {DisPreset::kFine, DisPresetName(DisPreset::kFine)}},
                "DIS quality preset (fine: medium refined to full resolution)")
          .Int("window_px", &FlowParams::window_px, "px", 5, 101, "Sparse flow: window side (odd)")
          .Int("pyramid_levels", &FlowParams::pyramid_levels, "", 0, 8,
               "Sparse flow: pyramid levels")
          .Double("fb_relative", &FlowParams::fb_relative, "", 0.0, 10.0,
                  "Forward-backward check: relative tolerance on |F|^2 + |B|^2")
          .Double("fb_absolute_px2", &FlowParams::fb_absolute_px2, "px^2", 0.0, 10000.0,
                  "Forward-backward check: absolute tolerance on the squared round-trip error");
  static const auto table =
      ParamTable<TrackParams>("track")
          .Int("max_points", &TrackParams::max_points, "points", 0, 1000000,
               "K_max, most simultaneously active points (0: the project's drone count)")
          .Int("horizon_frames", &TrackParams::horizon_frames, "frames", 2, 64,
               "h: frames per psi_T call incl. the start frame; insertion every h - 1 frames")
          .Double("track_weight", &TrackParams::track_weight, "", -1.0, 10.0,
                  "w_track of eq. 5 (-1: tuned for the drone count)")
          .Double("repel_weight", &TrackParams::repel_weight, "", -1.0, 10.0,
                  "w_repel of eq. 5 (-1: tuned)")
          .Double("boundary_weight", &TrackParams::boundary_weight, "", -1.0, 10.0,
                  "w_bound of eq. 5 (-1: tuned)")
          .Double("repel_radius_factor", &TrackParams::repel_radius_factor, "", -1.0, 10.0,
                  "r_repel / l_rho (-1: the authors' tuned value, 1.5 from 250 drones up)")
          .Double("boundary_margin_px", &TrackParams::boundary_margin_px, "px", -1.0, 1000.0,
                  "Boundary force acts within this distance of the mask edge (-1: tuned)")
          .Double("crowd_factor", &TrackParams::crowd_factor, "", -1.0, 10.0,
                  "alpha_crowd = d_crowd / l_rho of eq. 7 (-1: tuned)")
          .Double("coverage_factor", &TrackParams::coverage_factor, "", -1.0, 10.0,
                  "alpha_cov = d_cov / l_rho of eq. 8 (-1: tuned)")
          .Double("outlier_margin_px", &TrackParams::outlier_margin_px, "px", 0.0, 1000.0,
                  "d_outlier of eq. 6: points further outside the mask are culled")
          .Double("force_time", &TrackParams::force_time, "", 0.01, 100.0,
                  "Pseudo-time of the eq. 5 integration per frame (lag = exp(-w_track * it))")
          .Bool("force_from_target", &TrackParams::force_from_target,
                "Start the eq. 5 integration at psi_T's target (no lag when no other force acts) "
                "instead of at the previous position")
          .Int("force_substeps", &TrackParams::force_substeps, "", 1, 100,
               "Integration steps of eq. 5 per frame")
          .Int("crowd_substeps", &TrackParams::crowd_substeps, "", 0, 20,
               "Interpolated sub-steps between frames checked for overcrowding")
          .Bool("cull_occluded", &TrackParams::cull_occluded,
                "End segments whose point fails the forward-backward check")
          .Int("kmeans_samples_per_point", &TrackParams::kmeans_samples_per_point, "", 0, 10000,
               "K-means mask subsample per point (0: every pixel)")
          .Int("kmeans_iterations", &TrackParams::kmeans_iterations, "", 1, 1000,
               "Lloyd iterations of the CVT sampling")
          .Int("insertion_kmeans_iterations", &TrackParams::insertion_kmeans_iterations, "", 0,
               1000, "Lloyd iterations after insertion, existing points fixed (0: none)")
          .Double("colour_radius_factor", &TrackParams::colour_radius_factor, "", 0.0, 10.0,
                  "Colour disk radius / l_rho")
          .Include(&TrackParams::flow, flow_table, "flow_");
  return table;
}

}  // namespace swan::track
