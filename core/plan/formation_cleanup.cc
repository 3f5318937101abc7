#include "core/common/kd_tree.h"
#include "core/plan/formation_cleanup.h"

#include <tbb/parallel_for.h>

#include <algorithm>
#include <cmath>
#include <utility>


namespace swan::plan {
namespace {

// The segments active at each frame of [first, last].
struct FrameIndex {
  int first = 0;
  std::vector<std::vector<int>> active;  // per frame, segment indices in order
};

FrameIndex IndexFrames(const std::vector<FormationSegment>& segments) {
  FrameIndex index;
  if (segments.empty()) return index;
  int first = segments.front().start_frame;
  int last = first;
  for (const auto& s : segments) {
    first = std::min(first, s.start_frame);
    last = std::max(last, s.start_frame + s.frame_count - 1);
  }
  index.first = first;
  index.active.resize(static_cast<std::size_t>(last - first + 1));
  for (int i = 0; i < static_cast<int>(segments.size()); ++i) {
    const auto& s = segments[static_cast<std::size_t>(i)];
    for (int f = s.start_frame; f < s.start_frame + s.frame_count; ++f) {
      index.active[static_cast<std::size_t>(f - first)].push_back(i);
    }
  }
  return index;
}

double Median(std::vector<double>& v) {
  const auto mid = v.begin() + static_cast<std::ptrdiff_t>(v.size() / 2);
  std::nth_element(v.begin(), mid, v.end());
  return *mid;
}

FormationSegment Refit(int track_index, int start_frame, std::vector<Eigen::Vector2d> points,
                       std::vector<Rgb> colours, bool gcv) {
  FormationSegment out;
  out.track_index = track_index;
  out.start_frame = start_frame;
  out.frame_count = static_cast<int>(points.size());
  // Corrected frames are already smooth: a light fixed smoothing keeps the corrections.
  constexpr double kCorrectedLambda = 1.0;
  out.spline = gcv ? SmoothingSpline::Fit(start_frame, points)
                   : SmoothingSpline::FitWithLambda(start_frame, points, kCorrectedLambda);
  out.colours = std::move(colours);
  return out;
}

}  // namespace

std::vector<FormationSegment> SplitGlitches(std::vector<FormationSegment> segments,
                                            const TrackSet& tracks, double spacing_px,
                                            const GlitchParams& params, GlitchSummary* report) {
  GlitchSummary local;
  GlitchSummary& rep = report ? *report : local;
  rep = {};
  if (segments.empty() || !(spacing_px > 0.0)) return segments;
  const FrameIndex index = IndexFrames(segments);
  // cut[i] holds the frames f of segment i whose step f -> f + 1 is a glitch.
  std::vector<std::vector<int>> cuts(segments.size());
  std::vector<std::vector<std::pair<int, int>>> found(index.active.size());  // (segment, frame)
  auto raw = [&](int seg, int f) -> Eigen::Vector2d {
    const auto& s = segments[static_cast<std::size_t>(seg)];
    const auto& t = tracks.segments[static_cast<std::size_t>(s.track_index)];
    return t.positions_px[static_cast<std::size_t>(f - t.start_frame)].cast<double>();
  };
  const int k = std::max(1, params.neighbours);
  tbb::parallel_for(
      std::size_t{0}, index.active.size() > 0 ? index.active.size() - 1 : 0, [&](std::size_t fi) {
        const int f = index.first + static_cast<int>(fi);
        // The points that step from f to f + 1.
        std::vector<int> ids;
        for (int seg : index.active[fi]) {
          const auto& s = segments[static_cast<std::size_t>(seg)];
          if (f + 1 < s.start_frame + s.frame_count) ids.push_back(seg);
        }
        if (static_cast<int>(ids.size()) < k + 1) return;
        std::vector<Eigen::Vector2d> pos(ids.size());
        std::vector<Eigen::Vector2d> step(ids.size());
        for (std::size_t j = 0; j < ids.size(); ++j) {
          pos[j] = raw(ids[j], f);
          step[j] = raw(ids[j], f + 1) - pos[j];
        }
        PointCloud<2> cloud{&pos};
        KdTree<2> tree(2, cloud, nanoflann::KDTreeSingleIndexAdaptorParams(10));
        std::vector<std::size_t> nn(static_cast<std::size_t>(k) + 1);
        std::vector<double> d2(static_cast<std::size_t>(k) + 1);
        std::vector<double> xs;
        std::vector<double> ys;
        std::vector<double> dev;
        for (std::size_t j = 0; j < ids.size(); ++j) {
          const double q[2] = {pos[j].x(), pos[j].y()};
          const std::size_t got =
              tree.knnSearch(q, static_cast<std::size_t>(k) + 1, nn.data(), d2.data());
          xs.clear();
          ys.clear();
          for (std::size_t m = 0; m < got; ++m) {
            if (nn[m] == j) continue;
            xs.push_back(step[nn[m]].x());
            ys.push_back(step[nn[m]].y());
          }
          if (xs.size() < 3) continue;
          const Eigen::Vector2d median(Median(xs), Median(ys));
          dev.clear();
          for (std::size_t m = 0; m < got; ++m) {
            if (nn[m] != j) dev.push_back((step[nn[m]] - median).norm());
          }
          const double spread = Median(dev);
          const double off = (step[j] - median).norm();
          if (off > params.spacing_factor * spacing_px && off > params.spread_factor * spread) {
            found[fi].push_back({ids[j], f});
          }
        }
      });
  for (const auto& frame : found) {
    for (const auto& [seg, f] : frame) cuts[static_cast<std::size_t>(seg)].push_back(f);
  }

  std::vector<FormationSegment> out;
  out.reserve(segments.size());
  for (std::size_t i = 0; i < segments.size(); ++i) {
    if (cuts[i].empty()) {
      out.push_back(std::move(segments[i]));
      continue;
    }
    ++rep.segments_cut;
    rep.glitches += static_cast<int>(cuts[i].size());
    std::sort(cuts[i].begin(), cuts[i].end());
    const FormationSegment& s = segments[i];
    const auto& t = tracks.segments[static_cast<std::size_t>(s.track_index)];
    int begin = s.start_frame;
    std::vector<int> ends = cuts[i];
    ends.push_back(s.start_frame + s.frame_count - 1);
    for (int end : ends) {
      const int length = end - begin + 1;
      if (length >= std::max(3, params.min_segment_frames)) {
        std::vector<Eigen::Vector2d> pts;
        std::vector<Rgb> colours;
        for (int f = begin; f <= end; ++f) {
          pts.push_back(t.positions_px[static_cast<std::size_t>(f - t.start_frame)].cast<double>());
          colours.push_back(s.colours[static_cast<std::size_t>(f - s.start_frame)]);
        }
        out.push_back(Refit(s.track_index, begin, std::move(pts), std::move(colours), true));
      } else if (length > 0) {
        ++rep.pieces_dropped;
      }
      begin = end + 1;
    }
  }
  return out;
}

namespace {

// Pairs closer than 1 in the normalised metric at one frame; optional moves of each point.
int CountAndSeparate(std::vector<Eigen::Vector2d>& q, std::vector<Eigen::Vector2d>* moves) {
  if (q.size() < 2) return 0;
  PointCloud<2> cloud{&q};
  KdTree<2> tree(2, cloud, nanoflann::KDTreeSingleIndexAdaptorParams(10));
  std::vector<std::pair<std::size_t, double>> hits;
  int close = 0;
  for (std::size_t j = 0; j < q.size(); ++j) {
    hits.clear();
    const double p[2] = {q[j].x(), q[j].y()};
    tree.radiusSearch(p, 1.0, hits, nanoflann::SearchParams(32, 0.0f, false));
    for (const auto& [m, dist2] : hits) {
      if (m <= j) continue;
      ++close;
      if (moves == nullptr) continue;
      Eigen::Vector2d d = q[m] - q[j];
      double n = d.norm();
      if (n < 1e-9) {
        // Coincident points: split them along image x, the lower index to the left.
        d = Eigen::Vector2d::UnitX();
        n = 0.0;
      } else {
        d /= n;
      }
      // Each point takes half the deficit, a little more so the pair ends just outside.
      constexpr double kOvershoot = 1.02;
      const Eigen::Vector2d push = 0.5 * (kOvershoot - n) * d;
      (*moves)[j] -= push;
      (*moves)[m] += push;
    }
  }
  return close;
}

}  // namespace

void SeparateClosePairs(std::vector<FormationSegment>& segments, const Eigen::Vector2d& radii_px,
                        double metres_per_pixel, SeparationSummary* report) {
  SeparationSummary local;
  SeparationSummary& rep = report ? *report : local;
  rep = {};
  if (segments.empty() || !(radii_px.minCoeff() > 0.0)) return;
  const FrameIndex index = IndexFrames(segments);
  const Eigen::Vector2d inv = radii_px.cwiseInverse();
  // Corrected positions per segment and frame (pixels); empty until a point moves.
  std::vector<std::vector<Eigen::Vector2d>> moved(segments.size());
  std::vector<std::vector<Eigen::Vector2d>> offsets(index.active.size());
  std::vector<int> close_before(index.active.size(), 0);
  constexpr int kIterations = 6;
  // The active points of frame index `fi` in the normalised metric.
  auto normalised_at = [&](std::size_t fi) {
    const int f = index.first + static_cast<int>(fi);
    const auto& ids = index.active[fi];
    std::vector<Eigen::Vector2d> q(ids.size());
    for (std::size_t j = 0; j < ids.size(); ++j) {
      q[j] = segments[static_cast<std::size_t>(ids[j])].spline.Evaluate(f).cwiseProduct(inv);
    }
    return q;
  };
  tbb::parallel_for(std::size_t{0}, index.active.size(), [&](std::size_t fi) {
    const auto& ids = index.active[fi];
    std::vector<Eigen::Vector2d> q = normalised_at(fi);
    const std::vector<Eigen::Vector2d> start = q;
    for (int it = 0; it < kIterations; ++it) {
      std::vector<Eigen::Vector2d> moves(q.size(), Eigen::Vector2d::Zero());
      const int close = CountAndSeparate(q, &moves);
      if (it == 0) close_before[fi] = close;
      if (close == 0) break;
      for (std::size_t j = 0; j < q.size(); ++j) q[j] += moves[j];
    }
    auto& off = offsets[fi];
    off.resize(ids.size());
    for (std::size_t j = 0; j < ids.size(); ++j) {
      off[j] = (q[j] - start[j]).cwiseProduct(radii_px);
    }
  });
  for (int c : close_before) rep.close_pairs_before += c;
  // Each segment's moves per frame, then smoothed over time (a triangle of half width
  // kMoveSmoothingFrames): moves that change from frame to frame would add acceleration, and the
  // acceleration sets the tempo (measured: a point that slipped onto its neighbour slowed a
  // synthetic ring 1.9 x with unsmoothed moves).
  constexpr int kMoveSmoothingFrames = 4;
  std::vector<std::vector<Eigen::Vector2d>> raw_moves(segments.size());
  for (std::size_t fi = 0; fi < index.active.size(); ++fi) {
    const int f = index.first + static_cast<int>(fi);
    const auto& ids = index.active[fi];
    for (std::size_t j = 0; j < ids.size(); ++j) {
      const Eigen::Vector2d& o = offsets[fi][j];
      if (o.squaredNorm() == 0.0) continue;
      const auto& s = segments[static_cast<std::size_t>(ids[j])];
      auto& m = raw_moves[static_cast<std::size_t>(ids[j])];
      if (m.empty()) m.assign(static_cast<std::size_t>(s.frame_count), Eigen::Vector2d::Zero());
      m[static_cast<std::size_t>(f - s.start_frame)] = o;
      ++rep.point_frames_moved;
    }
  }
  for (std::size_t i = 0; i < segments.size(); ++i) {
    const auto& m = raw_moves[i];
    if (m.empty()) continue;
    const auto& s = segments[i];
    const int n = s.frame_count;
    moved[i].resize(static_cast<std::size_t>(n));
    for (int g = 0; g < n; ++g) {
      Eigen::Vector2d acc = Eigen::Vector2d::Zero();
      double weights = 0.0;
      for (int k = -kMoveSmoothingFrames; k <= kMoveSmoothingFrames; ++k) {
        const int h = std::clamp(g + k, 0, n - 1);
        const double w = kMoveSmoothingFrames + 1 - std::abs(k);
        acc += w * m[static_cast<std::size_t>(h)];
        weights += w;
      }
      const Eigen::Vector2d move = acc / weights;
      rep.max_move_m = std::max(rep.max_move_m, move.norm() * metres_per_pixel);
      moved[i][static_cast<std::size_t>(g)] = s.spline.Evaluate(s.start_frame + g) + move;
    }
  }
  tbb::parallel_for(std::size_t{0}, segments.size(), [&](std::size_t i) {
    if (moved[i].empty()) return;
    FormationSegment& s = segments[i];
    s = Refit(s.track_index, s.start_frame, std::move(moved[i]), std::move(s.colours), false);
  });
  // What is left after the refit (its light smoothing gives back a little of each move).
  std::vector<int> close_after(index.active.size(), 0);
  tbb::parallel_for(std::size_t{0}, index.active.size(), [&](std::size_t fi) {
    std::vector<Eigen::Vector2d> q = normalised_at(fi);
    close_after[fi] = CountAndSeparate(q, nullptr);
  });
  for (int c : close_after) rep.close_pairs_after += c;
}

}  // namespace swan::plan
