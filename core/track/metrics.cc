#include "core/track/metrics.h"

#include <tbb/blocked_range.h>
#include <tbb/parallel_for.h>

#include <algorithm>
#include <cmath>
#include <map>
#include <memory>
#include <nanoflann.hpp>
#include <numbers>
#include <opencv2/imgproc.hpp>
#include <string>

#include "core/studio/studio_ground_truth.h"
#include "core/track/point_ops.h"

namespace swan::track {
namespace {

// Surface points of one part in one frame, embedded as (cos 2 pi u, sin 2 pi u) / (2 pi) and v,
// so that Euclidean distance approximates the (u, v) distance with u wrapping at the seam.
struct SurfaceCloud {
  std::vector<std::array<float, 3>> uv;
  std::vector<Point> pixel;  // centre of the pixel showing each surface point
  [[nodiscard]] std::size_t kdtree_get_point_count() const { return uv.size(); }
  [[nodiscard]] float kdtree_get_pt(std::size_t i, std::size_t d) const { return uv[i][d]; }
  template <class BBox>
  bool kdtree_get_bbox(BBox& /*bbox*/) const {
    return false;
  }
};
using SurfaceTree =
    nanoflann::KDTreeSingleIndexAdaptor<nanoflann::L2_Simple_Adaptor<float, SurfaceCloud>,
                                        SurfaceCloud, 3, std::uint32_t>;

std::array<float, 3> Embed(float u, float v) {
  constexpr float kInvTwoPi = 0.5F / std::numbers::pi_v<float>;
  const float a = 2.0F * std::numbers::pi_v<float> * u;
  return {std::cos(a) * kInvTwoPi, std::sin(a) * kInvTwoPi, v};
}

struct PartIndex {
  SurfaceCloud cloud;
  std::unique_ptr<SurfaceTree> tree;
};

std::map<int, PartIndex> BuildSurfaceIndex(const cv::Mat& surface) {
  std::map<int, PartIndex> parts;
  for (int r = 0; r < surface.rows; ++r) {
    const auto* row = surface.ptr<cv::Vec3w>(r);
    for (int c = 0; c < surface.cols; ++c) {
      const studio::SurfaceSample s = studio::DecodeSurfacePixel(row[c]);
      if (s.part == 0) continue;
      PartIndex& p = parts[s.part];
      p.cloud.uv.push_back(Embed(s.u, s.v));
      p.cloud.pixel.emplace_back(static_cast<float>(c) + 0.5F, static_cast<float>(r) + 0.5F);
    }
  }
  for (auto& [id, p] : parts) {
    p.tree =
        std::make_unique<SurfaceTree>(3, p.cloud, nanoflann::KDTreeSingleIndexAdaptorParams(10));
  }
  return parts;
}

studio::SurfaceSample SampleAt(const cv::Mat& surface, const Point& p) {
  const int c = static_cast<int>(std::floor(p.x()));
  const int r = static_cast<int>(std::floor(p.y()));
  if (c < 0 || r < 0 || c >= surface.cols || r >= surface.rows) return {};
  return studio::DecodeSurfacePixel(surface.at<cv::Vec3w>(r, c));
}

double Percentile(std::vector<double> values, double q) {
  if (values.empty()) return 0.0;
  std::sort(values.begin(), values.end());
  const double pos = q * static_cast<double>(values.size() - 1);
  const auto lo = static_cast<std::size_t>(std::floor(pos));
  const std::size_t hi = std::min(lo + 1, values.size() - 1);
  return values[lo] + (pos - static_cast<double>(lo)) * (values[hi] - values[lo]);
}

}  // namespace

Expected<TrackMetrics> ComputeTrackMetrics(const TrackSet& tracks, const MaskSequence& masks,
                                           const MetricsOptions& options) {
  if (masks.Width() != tracks.width || masks.Height() != tracks.height ||
      masks.FrameCount() != tracks.frame_count) {
    return MakeError(ErrorCode::kInvalidArgument,
                     "track metrics: the masks (" + std::to_string(masks.FrameCount()) +
                         " frames) do not match the track set (" +
                         std::to_string(tracks.frame_count) + " frames) in size or length");
  }
  const int frames = tracks.frame_count;
  TrackMetrics m;
  m.segments = static_cast<int>(tracks.segments.size());
  std::vector<Points> active(static_cast<std::size_t>(frames));
  for (const TrackSegment& seg : tracks.segments) {
    for (int k = 0; k < seg.Length(); ++k) {
      active[static_cast<std::size_t>(seg.start_frame + k)].push_back(
          seg.positions_px[static_cast<std::size_t>(k)]);
    }
  }
  m.coverage.assign(static_cast<std::size_t>(frames), 0.0);
  std::vector<double> uniformity(static_cast<std::size_t>(frames), -1.0);
  std::vector<int> area(static_cast<std::size_t>(frames), 0);
  tbb::parallel_for(0, frames, [&](int f) {
    const auto uf = static_cast<std::size_t>(f);
    const cv::Mat mask = masks.Frame(f);
    area[uf] = cv::countNonZero(mask);
    if (area[uf] > 0 && !active[uf].empty()) {
      cv::Mat seeds(mask.size(), CV_8UC1, cv::Scalar(255));
      for (const Point& p : active[uf]) {
        const int c = std::clamp(static_cast<int>(std::floor(p.x())), 0, mask.cols - 1);
        const int r = std::clamp(static_cast<int>(std::floor(p.y())), 0, mask.rows - 1);
        seeds.at<std::uint8_t>(r, c) = 0;
      }
      cv::Mat dist;
      cv::distanceTransform(seeds, dist, cv::DIST_L2, cv::DIST_MASK_PRECISE, CV_32F);
      int covered = 0;
      for (int r = 0; r < mask.rows; ++r) {
        const auto* mr = mask.ptr<std::uint8_t>(r);
        const auto* dr = dist.ptr<float>(r);
        for (int c = 0; c < mask.cols; ++c) {
          if (mr[c] != 0 && dr[c] <= options.d_cov_px) ++covered;
        }
      }
      m.coverage[uf] = static_cast<double>(covered) / area[uf];
    }
    if (active[uf].size() >= 2) {
      const std::vector<float> nn = NearestNeighbourDistances(active[uf]);
      double sum = 0.0;
      double sq = 0.0;
      for (float d : nn) {
        sum += d;
        sq += static_cast<double>(d) * d;
      }
      const double n = static_cast<double>(nn.size());
      const double mean = sum / n;
      const double var = std::max(0.0, sq / n - mean * mean);
      uniformity[uf] = mean > 0.0 ? std::sqrt(var) / mean : 0.0;
    }
  });
  int max_area = 0;
  for (int a : area) max_area = std::max(max_area, a);
  double cov_sum = 0.0;
  int cov_frames = 0;
  m.coverage_min = 1.0;
  double ratio_sum = 0.0;
  int ratio_frames = 0;
  m.active_ratio_min = options.max_points > 0 ? 1e9 : 0.0;
  double uni_sum = 0.0;
  int uni_frames = 0;
  double active_sum = 0.0;
  for (int f = 0; f < frames; ++f) {
    const auto uf = static_cast<std::size_t>(f);
    active_sum += static_cast<double>(active[uf].size());
    if (area[uf] > 0) {
      cov_sum += m.coverage[uf];
      ++cov_frames;
      m.coverage_min = std::min(m.coverage_min, m.coverage[uf]);
      if (options.max_points > 0 && max_area > 0) {
        const std::int64_t num = static_cast<std::int64_t>(options.max_points) * area[uf];
        const auto target = static_cast<double>((num + max_area - 1) / max_area);
        const double ratio = static_cast<double>(active[uf].size()) / target;
        ratio_sum += ratio;
        ++ratio_frames;
        m.active_ratio_min = std::min(m.active_ratio_min, ratio);
      }
    }
    if (uniformity[uf] >= 0.0) {
      uni_sum += uniformity[uf];
      ++uni_frames;
    }
  }
  m.coverage_mean = cov_frames > 0 ? cov_sum / cov_frames : 0.0;
  if (cov_frames == 0) m.coverage_min = 0.0;
  m.active_ratio_mean = ratio_frames > 0 ? ratio_sum / ratio_frames : 0.0;
  if (ratio_frames == 0) m.active_ratio_min = 0.0;
  m.uniformity_cv = uni_frames > 0 ? uni_sum / uni_frames : 0.0;
  m.mean_active = frames > 0 ? active_sum / frames : 0.0;
  int ended = 0;
  for (const TrackSegment& seg : tracks.segments) {
    if (seg.EndFrame() < frames) ++ended;
  }
  const double duration_s = frames / tracks.fps;
  m.churn_per_point_s =
      m.mean_active > 0.0 && duration_s > 0.0 ? ended / (m.mean_active * duration_s) : 0.0;
  return m;
}

Expected<void> AddGroundTruthMetrics(const TrackSet& tracks, const std::vector<cv::Mat>& surface,
                                     const MetricsOptions& options, TrackMetrics& metrics) {
  if (static_cast<int>(surface.size()) != tracks.frame_count) {
    return MakeError(ErrorCode::kInvalidArgument,
                     "track metrics: " + std::to_string(surface.size()) +
                         " surface maps for a track set of " + std::to_string(tracks.frame_count) +
                         " frames");
  }
  for (const cv::Mat& s : surface) {
    if (s.cols != tracks.width || s.rows != tracks.height || s.type() != CV_16UC3) {
      return MakeError(ErrorCode::kInvalidArgument,
                       "track metrics: a surface map is not a " + std::to_string(tracks.width) +
                           "x" + std::to_string(tracks.height) + " CV_16UC3 image");
    }
  }
  const int frames = tracks.frame_count;
  const int window = std::max(1, static_cast<int>(std::lround(tracks.fps)));
  // Drift: frames g = f + W in parallel, each with its own surface index.
  std::vector<std::vector<double>> per_frame(static_cast<std::size_t>(std::max(0, frames)));
  const auto max_uv_sq = static_cast<float>(options.max_uv_distance * options.max_uv_distance);
  tbb::parallel_for(window, std::max(window, frames), [&](int g) {
    const int f = g - window;
    const std::map<int, PartIndex> index = BuildSurfaceIndex(surface[static_cast<std::size_t>(g)]);
    std::vector<double>& out = per_frame[static_cast<std::size_t>(g)];
    for (const TrackSegment& seg : tracks.segments) {
      if (!seg.IsActive(f) || !seg.IsActive(g)) continue;
      const Point& start = seg.positions_px[static_cast<std::size_t>(f - seg.start_frame)];
      const studio::SurfaceSample s = SampleAt(surface[static_cast<std::size_t>(f)], start);
      if (s.part == 0) continue;
      const auto it = index.find(s.part);
      if (it == index.end()) continue;
      const std::array<float, 3> q = Embed(s.u, s.v);
      std::uint32_t nearest = 0;
      float dist_sq = 0.0F;
      it->second.tree->knnSearch(q.data(), 1, &nearest, &dist_sq);
      if (dist_sq > max_uv_sq) continue;
      const Point& now = seg.positions_px[static_cast<std::size_t>(g - seg.start_frame)];
      out.push_back((now - it->second.cloud.pixel[nearest]).norm());
    }
  });
  std::vector<double> drift;
  for (const auto& v : per_frame) drift.insert(drift.end(), v.begin(), v.end());
  metrics.drift_samples = static_cast<std::int64_t>(drift.size());
  if (!drift.empty()) {
    double sum = 0.0;
    for (double d : drift) sum += d;
    metrics.drift_mean_px = sum / static_cast<double>(drift.size());
    metrics.drift_median_px = Percentile(drift, 0.5);
    metrics.drift_p90_px = Percentile(drift, 0.9);
  }
  // Part jumps.
  std::vector<char> jumped(tracks.segments.size(), 0);
  std::vector<char> counted(tracks.segments.size(), 0);
  tbb::parallel_for(std::size_t{0}, tracks.segments.size(), [&](std::size_t i) {
    const TrackSegment& seg = tracks.segments[i];
    int home = 0;
    int run = 0;
    for (int k = 0; k < seg.Length(); ++k) {
      const int part = SampleAt(surface[static_cast<std::size_t>(seg.start_frame + k)],
                                seg.positions_px[static_cast<std::size_t>(k)])
                           .part;
      if (part == 0) continue;
      if (home == 0) {
        home = part;
        counted[i] = 1;
        continue;
      }
      run = part == home ? 0 : run + 1;
      if (run >= options.part_jump_min_frames) {
        jumped[i] = 1;
        break;
      }
    }
  });
  int total = 0;
  int jumps = 0;
  for (std::size_t i = 0; i < jumped.size(); ++i) {
    total += counted[i];
    jumps += jumped[i];
  }
  metrics.part_jump_rate = total > 0 ? static_cast<double>(jumps) / total : 0.0;
  return {};
}

nlohmann::json MetricsToJson(const TrackMetrics& m, bool per_frame) {
  const auto opt = [](const std::optional<double>& v) {
    return v ? nlohmann::json(*v) : nlohmann::json(nullptr);
  };
  nlohmann::json j = {{"coverage_mean", m.coverage_mean},
                      {"coverage_min", m.coverage_min},
                      {"active_ratio_mean", m.active_ratio_mean},
                      {"active_ratio_min", m.active_ratio_min},
                      {"churn_per_point_s", m.churn_per_point_s},
                      {"uniformity_cv", m.uniformity_cv},
                      {"segments", m.segments},
                      {"mean_active", m.mean_active},
                      {"drift_median_px", opt(m.drift_median_px)},
                      {"drift_mean_px", opt(m.drift_mean_px)},
                      {"drift_p90_px", opt(m.drift_p90_px)},
                      {"drift_samples", m.drift_samples},
                      {"part_jump_rate", opt(m.part_jump_rate)}};
  if (per_frame) j["coverage"] = m.coverage;
  return j;
}

}  // namespace swan::track
