#include "core/common/kd_tree.h"
#include "core/plan/show_planner.h"

#include <tbb/blocked_range.h>
#include <tbb/parallel_for.h>

#include <algorithm>
#include <cmath>
#include <limits>
#include <numeric>
#include <optional>
#include <string>

#include "core/plan/conflict_index.h"
#include "core/plan/formation_cleanup.h"
#include "core/plan/hungarian.h"
#include "core/plan/quintic.h"

namespace swan::plan {

const ParamTable<PlanParams>& PlanParamTable() {
  static const auto table =
      ParamTable<PlanParams>("plan")
          .String("vehicle_preset", &PlanParams::vehicle_preset,
                  "Vehicle preset whose limits, volume and pads the show is planned for "
                  "(crazyflie-indoor, crazyflie-sim, outdoor)")
          .Enum("show_plane", &PlanParams::show_plane,
                {{PlaneChoice::kPreset, "preset"},
                 {PlaneChoice::kVertical, "vertical"},
                 {PlaneChoice::kHorizontal, "horizontal"}},
                "Show plane (DESIGN.md §5); preset: the vehicle preset's default")
          .Double("altitude_m", &PlanParams::altitude_m, "m", -1.0, 10000.0,
                  "Vertical plane: image bottom altitude; horizontal: plane altitude; negative: "
                  "the preset's")
          .Int("min_segment_frames", &PlanParams::min_segment_frames, "frames", 3, 100000,
               "Segments shorter than this are dropped")
          .Double("target_spacing_m", &PlanParams::target_spacing_m, "m", -1.0, 1000.0,
                  "Median nearest-neighbour distance of the formation; negative: the vehicle "
                  "preset's formation spacing")
          .Double("close_pair_fraction", &PlanParams::close_pair_fraction, "", 0.3, 1.0,
                  "Pairs closer than this x the target spacing (envelope metric) are pushed "
                  "apart before the safety filter")
          .Int("nn_samples_per_frame", &PlanParams::nn_samples_per_frame, "", 1, 16,
               "Time samples per video frame for the nearest-neighbour statistic")
          .Double("segment_speed_factor", &PlanParams::segment_speed_factor, "", 0.01, 1.0,
                  "Peak segment speed, x the preset's max speed")
          .Double("segment_accel_factor", &PlanParams::segment_accel_factor, "", 0.01, 1.0,
                  "Peak segment acceleration, x the preset's max acceleration")
          .Double("tempo_change_per_s", &PlanParams::tempo_change_per_s, "1/s", 0.0, 10.0,
                  "Largest rate of change of the log playback rate (how fast the tempo may "
                  "change)")
          .Double("max_slowdown", &PlanParams::max_slowdown, "", 0.0, 1e6,
                  "Slowest playback relative to the source clip the artist accepts (0: any)")
          .Double("max_show_duration_s", &PlanParams::max_show_duration_s, "s", 0.0, 1e6,
                  "Longest show accepted; a longer plan fails with the shortest achievable "
                  "duration (0: any)")
          .Double("glitch_spacing_factor", &PlanParams::glitch_spacing_factor, "", 0.0, 1000.0,
                  "A one-frame jump off the neighbours' motion by more than this x the median "
                  "spacing is a tracking glitch")
          .Double("glitch_spread_factor", &PlanParams::glitch_spread_factor, "", 0.0, 1000.0,
                  "... and by more than this x the neighbours' own spread")
          .Double("align_weight", &PlanParams::align_weight, "", 0.0, 1000.0,
                  "w_align of eq. 13 (velocity misalignment against distance)")
          .Int("transition_candidates", &PlanParams::transition_candidates, "", 0, 100000,
               "Cheapest feasible transition arcs kept per segment end (0: all)")
          .Double("transition_speed_factor", &PlanParams::transition_speed_factor, "", 0.01, 1.0,
                  "Transition speed limit for eq. 9, x the preset's max speed")
          .Double("transition_accel_factor", &PlanParams::transition_accel_factor, "", 0.01, 1.0,
                  "Transition acceleration limit for eq. 9, x the preset's")
          .Double("takeoff_speed_factor", &PlanParams::takeoff_speed_factor, "", 0.01, 1.0,
                  "Takeoff/landing speed limit, x the preset's")
          .Double("takeoff_accel_factor", &PlanParams::takeoff_accel_factor, "", 0.01, 1.0,
                  "Takeoff/landing acceleration limit, x the preset's")
          .Double("final_speed_factor", &PlanParams::final_speed_factor, "", 0.01, 1.0,
                  "Final speed limit after the global time stretch, x the preset's")
          .Double("final_accel_factor", &PlanParams::final_accel_factor, "", 0.01, 1.0,
                  "Final acceleration limit after the global time stretch, x the preset's")
          .Double("conflict_envelope_scale", &PlanParams::conflict_envelope_scale, "", 0.0, 10.0,
                  "Envelope of the planner's conflict checks, x the preset's envelope")
          .Double("conflict_sample_s", &PlanParams::conflict_sample_s, "s", 0.005, 1.0,
                  "Time step of the planner's conflict checks")
          .Double("bump_step_m", &PlanParams::bump_step_m, "m", 0.001, 10.0,
                  "Depth increment of the orthogonal bumps that clear a transition")
          .Int("bump_max_tries", &PlanParams::bump_max_tries, "", 0, 1000,
               "Bump depths tried before a transition conflict is reported")
          .Double("stagger_step_s", &PlanParams::stagger_step_s, "s", 0.01, 60.0,
                  "Approach slow-down added per stagger try of a conflicting takeoff or landing")
          .Int("stagger_max_steps", &PlanParams::stagger_max_steps, "", 0, 100,
               "Stagger tries before a takeoff or landing conflict is reported")
          .Double("pad_margin_m", &PlanParams::pad_margin_m, "m", 0.0, 1000.0,
                  "Vertical plane: gap between the formation plane and the pad grid")
          .Int("led_smoothing_frames", &PlanParams::led_smoothing_frames, "frames", 0, 100,
               "Half width of the moving average over tracked colours")
          .Double("led_dim", &PlanParams::led_dim, "", 0.0, 1.0,
                  "LED brightness outside active phases (0: off)")
          .Enum("led_colours", &PlanParams::led_colours,
                {{LedColourMode::kTracked, "tracked"},
                 {LedColourMode::kLuminancePlasma, "luminance-plasma"}},
                "LED colour: the tracked colour with a brightness floor, or the reference's "
                "luminance through the plasma map")
          .Double("led_min_brightness", &PlanParams::led_min_brightness, "", 0.0, 1.0,
                  "tracked: the least brightness of an LED (its largest channel, x 255), hue "
                  "kept")
          .Bool("allow_extra_drones", &PlanParams::allow_extra_drones,
                "Plan with extra drones when the fleet is short instead of failing")
          .Double("csv_rate_hz", &PlanParams::csv_rate_hz, "Hz", 0.0, 1000.0,
                  "Sample rate of the per-drone CSV files (0: none)")
          .Retired("nn_percentile",
                   "the formation is now scaled by its median spacing; set "
                   "plan.target_spacing_m instead")
          .Retired("segment_spacing_factor",
                   "replaced by plan.target_spacing_m (metres; the median spacing, not the "
                   "0.5th-percentile one)");
  return table;
}

Expected<void> PlanParams::Validate() const {
  auto preset = FindVehiclePreset(vehicle_preset);
  if (!preset) {
    return MakeError(ErrorCode::kInvalidParams, "plan.vehicle_preset: " + preset.error().message);
  }
  // Pairs are separated to close_pair_fraction x the spacing, which must clear the envelope.
  const double least = preset->envelope_xy_m / close_pair_fraction;
  if (target_spacing_m >= 0.0 && target_spacing_m < least) {
    char buf[320];
    std::snprintf(buf, sizeof buf,
                  "plan.target_spacing_m = %.3f m is below what the envelope of '%s' allows: "
                  "at least %.3f m (its horizontal envelope %.3f m / plan.close_pair_fraction "
                  "%.3f); raise it, or set -1 for the preset's %.3f m",
                  target_spacing_m, vehicle_preset.c_str(), least, preset->envelope_xy_m,
                  close_pair_fraction, preset->formation_spacing_m);
    return MakeError(ErrorCode::kInvalidParams, buf);
  }
  const double accel_needed = segment_speed_factor * preset->max_speed_mps * tempo_change_per_s;
  if (!(segment_accel_factor * preset->max_accel_mps2 > accel_needed)) {
    return MakeError(ErrorCode::kInvalidParams,
                     "plan.tempo_change_per_s = " + std::to_string(tempo_change_per_s) +
                         " leaves no acceleration for the formation's own motion (it takes "
                         "segment_speed_factor x max speed x the change rate); lower it");
  }
  if (!(segment_speed_factor < std::min(transition_speed_factor, takeoff_speed_factor)) ||
      !(segment_accel_factor < std::min(transition_accel_factor, takeoff_accel_factor))) {
    return MakeError(ErrorCode::kInvalidParams,
                     "plan.segment_speed_factor and plan.segment_accel_factor must be below the "
                     "transition and takeoff factors (a transition, takeoff or landing must be "
                     "able to reach a segment's speed and acceleration)");
  }
  if (max_slowdown > 0.0 && max_slowdown < 1.0) {
    return MakeError(ErrorCode::kInvalidParams,
                     "plan.max_slowdown = " + std::to_string(max_slowdown) +
                         " is below 1 (the show never plays faster than the clip); use 0 for "
                         "any slowdown or a value >= 1");
  }
  return {};
}

double PlanParams::TargetSpacing(const VehiclePreset& preset) const {
  return target_spacing_m >= 0.0 ? target_spacing_m : preset.formation_spacing_m;
}

int NextTrackerPointBudget(int current_budget, int fleet, int drones_needed) {
  if (fleet <= 0 || drones_needed <= 0) return current_budget;
  const double scale = kFleetFillTarget * fleet / drones_needed;
  if (drones_needed > fleet) {
    return std::max(
        1, std::min(current_budget - 1, static_cast<int>(std::floor(current_budget * scale))));
  }
  if (drones_needed < kFleetFillMin * fleet) {
    return std::max(current_budget + 1, static_cast<int>(std::ceil(current_budget * scale)));
  }
  return current_budget;
}

namespace {

ShowPlane ResolvePlane(const VehiclePreset& preset, PlaneChoice choice) {
  switch (choice) {
    case PlaneChoice::kVertical:
      return ShowPlane::kVertical;
    case PlaneChoice::kHorizontal:
      return ShowPlane::kHorizontal;
    case PlaneChoice::kPreset:
      break;
  }
  return preset.default_plane;
}

std::string Metres(double v) {
  char buf[64];
  std::snprintf(buf, sizeof buf, "%.2f", v);
  return buf;
}

}  // namespace

State3 Formation::StateAt(int i, double t_s) const {
  const FormationSegment& s = segments[static_cast<std::size_t>(i)];
  // x(t) = L X(u(t)) + o: v = L X_u u', a = L (X_uu u'^2 + X_u u'').
  const WarpState w = warp.At(std::clamp(t_s, s.start_s, s.end_s));
  const double frame = std::clamp(w.frame, static_cast<double>(s.start_frame),
                                  static_cast<double>(s.start_frame + s.frame_count - 1));
  const Eigen::Vector2d d1 = s.spline.Evaluate(frame, 1);
  State3 out;
  out.p = linear * s.spline.Evaluate(frame, 0) + offset;
  out.v = linear * d1 * w.rate_fps;
  out.a =
      linear * (s.spline.Evaluate(frame, 2) * w.rate_fps * w.rate_fps + d1 * w.rate_change_fps2);
  return out;
}

std::vector<SegmentEnds> Formation::Ends() const {
  std::vector<SegmentEnds> ends(segments.size());
  for (std::size_t i = 0; i < segments.size(); ++i) {
    ends[i].start_s = segments[i].start_s;
    ends[i].end_s = segments[i].end_s;
    ends[i].start = StateAt(static_cast<int>(i), segments[i].start_s);
    ends[i].end = StateAt(static_cast<int>(i), segments[i].end_s);
  }
  return ends;
}

Expected<Formation> PreprocessTracks(const TrackSet& tracks, const VehiclePreset& preset,
                                     const PlanParams& params, const Progress& progress,
                                     int* drones_that_fit) {
  if (auto valid = params.Validate(); !valid) return tl::unexpected<Error>(valid.error());
  if (auto valid = tracks.Validate(); !valid) {
    return tl::unexpected<Error>(valid.error().WithContext("plan input"));
  }
  Formation f;
  f.plane = ResolvePlane(preset, params.show_plane);
  std::vector<int> kept;
  for (int i = 0; i < static_cast<int>(tracks.segments.size()); ++i) {
    if (tracks.segments[static_cast<std::size_t>(i)].Length() >= params.min_segment_frames) {
      kept.push_back(i);
    }
  }
  f.dropped_segments = static_cast<int>(tracks.segments.size() - kept.size());
  if (kept.empty()) {
    return MakeError(ErrorCode::kInfeasible,
                     "none of the " + std::to_string(tracks.segments.size()) +
                         " track segments is at least plan.min_segment_frames = " +
                         std::to_string(params.min_segment_frames) +
                         " frames long; track longer segments or lower the limit");
  }
  f.segments.resize(kept.size());
  int first = std::numeric_limits<int>::max();
  int last = std::numeric_limits<int>::min();
  for (int i : kept) {
    const auto& s = tracks.segments[static_cast<std::size_t>(i)];
    first = std::min(first, s.start_frame);
    last = std::max(last, s.EndFrame() - 1);
  }
  f.first_frame = first;

  // Smoothing (GCV cubic spline per segment), in parallel: each segment writes its own slot.
  tbb::parallel_for(std::size_t{0}, kept.size(), [&](std::size_t k) {
    const auto& s = tracks.segments[static_cast<std::size_t>(kept[k])];
    std::vector<Eigen::Vector2d> pts(s.positions_px.size());
    for (std::size_t j = 0; j < pts.size(); ++j) pts[j] = s.positions_px[j].cast<double>();
    FormationSegment& out = f.segments[k];
    out.track_index = kept[k];
    out.start_frame = s.start_frame;
    out.frame_count = s.Length();
    out.spline = SmoothingSpline::Fit(s.start_frame, pts);
    out.colours.resize(s.colours_rgb.size());
    for (std::size_t j = 0; j < s.colours_rgb.size(); ++j) {
      out.colours[j] = LedColour(s.colours_rgb[j], params.led_colours, params.led_min_brightness);
    }
  });
  if (progress.IsCancelled()) return MakeError(ErrorCode::kCancelled, "planning cancelled");
  progress.Report(0.3, "smoothed segments");

  // Nearest-neighbour distances among simultaneously active points on a dense time grid.
  const int spf = params.nn_samples_per_frame;
  const int sample_count = (last - first) * spf + 1;
  std::vector<std::vector<double>> nn(static_cast<std::size_t>(sample_count));
  std::vector<int> active_count(static_cast<std::size_t>(sample_count), 0);
  tbb::parallel_for(0, sample_count, [&](int k) {
    const double t = first + static_cast<double>(k) / spf;
    std::vector<Eigen::Vector2d> pts;
    for (const auto& s : f.segments) {
      if (t >= s.start_frame && t <= s.start_frame + s.frame_count - 1) {
        pts.push_back(s.spline.Evaluate(t));
      }
    }
    active_count[static_cast<std::size_t>(k)] = static_cast<int>(pts.size());
    if (pts.size() < 2) return;
    PointCloud<2> cloud{&pts};
    KdTree<2> tree(2, cloud, nanoflann::KDTreeSingleIndexAdaptorParams(10));
    auto& out = nn[static_cast<std::size_t>(k)];
    out.reserve(pts.size());
    for (const auto& p : pts) {
      std::size_t idx[2];
      double d2[2];
      const double q[2] = {p.x(), p.y()};
      if (tree.knnSearch(q, 2, idx, d2) == 2) out.push_back(std::sqrt(d2[1]));
    }
  });
  std::vector<double> distances;
  for (const auto& v : nn) distances.insert(distances.end(), v.begin(), v.end());
  f.peak_active = *std::max_element(active_count.begin(), active_count.end());

  // The scale (issue 27): the median spacing meets the target, so the formation is as compact
  // as its typical neighbours allow; the few closer pairs are separated below.
  Eigen::Vector2d lo = Eigen::Vector2d::Constant(std::numeric_limits<double>::infinity());
  Eigen::Vector2d hi = -lo;
  auto bound_box = [&] {
    lo = Eigen::Vector2d::Constant(std::numeric_limits<double>::infinity());
    hi = -lo;
    for (const auto& s : f.segments) {
      for (int j = 0; j < s.frame_count; ++j) {
        const Eigen::Vector2d p = s.spline.Evaluate(s.start_frame + j);
        lo = lo.cwiseMin(p);
        hi = hi.cwiseMax(p);
      }
    }
  };
  bound_box();
  const double target_m = params.TargetSpacing(preset);
  f.target_spacing_m = target_m;
  double px_distance = 0.0;
  if (!distances.empty()) {
    const auto mid = distances.begin() + static_cast<std::ptrdiff_t>(distances.size() / 2);
    std::nth_element(distances.begin(), mid, distances.end());
    px_distance = *mid;
  }
  if (!(px_distance > 1e-6)) {
    // A single drone at a time, or coincident points: fall back to the formation's extent.
    px_distance = std::max(1.0, (hi - lo).maxCoeff());
  }
  f.median_spacing_px = px_distance;
  double s = target_m / px_distance;

  // Fit in the flight volume: a formation too large at the target spacing is shrunk, down to
  // the least spacing the envelope allows (the separation distance then meets the envelope).
  const Eigen::AlignedBox3d& vol = preset.flight_volume_m;
  const double width_px = std::max(hi.x() - lo.x(), 1e-9);
  const double height_px = std::max(hi.y() - lo.y(), 1e-9);
  double altitude = params.altitude_m;
  if (altitude < 0.0) {
    altitude = (f.plane == ShowPlane::kHorizontal && preset.default_plane == ShowPlane::kHorizontal)
                   ? preset.plane_offset_m
                   : preset.bottom_altitude_m;
  }
  double allowed_w = vol.sizes().x();
  double allowed_h = 0.0;
  if (f.plane == ShowPlane::kVertical) {
    allowed_h = vol.max().z() - altitude;
  } else {
    allowed_h = vol.sizes().y();
  }
  const double s_max = std::min(allowed_w / width_px, allowed_h / height_px);
  const double least_m = preset.envelope_xy_m / params.close_pair_fraction;
  {
    const double s_least = least_m / px_distance;
    f.volume_capacity = (s_max / s_least) * (s_max / s_least);
  }
  if (!(s <= s_max)) {
    const double s_least = least_m / px_distance;
    if (s_least <= s_max) {
      s = s_max;
      f.scale_set_by_volume = true;
    } else {
      const int fit = static_cast<int>(std::floor(f.peak_active * f.volume_capacity));
      if (drones_that_fit != nullptr) *drones_that_fit = fit;
      return MakeError(ErrorCode::kInfeasible,
                       "even at the least spacing the envelope allows (" + Metres(least_m) +
                           " m median, plan.target_spacing_m is " + Metres(target_m) +
                           " m) the formation is " + Metres(s_least * width_px) + " x " +
                           Metres(s_least * height_px) + " m, but vehicle preset '" + preset.name +
                           "' allows " + Metres(allowed_w) + " x " +
                           Metres(std::max(0.0, allowed_h)) + " m in its flight volume; about " +
                           std::to_string(fit) + " drones would fit (the formation has " +
                           std::to_string(f.peak_active) +
                           " at its peak): track fewer points or pick a larger preset");
    }
  }
  f.metres_per_pixel = s;

  // Tracking glitches do not set the pace: their segments are cut at the jump.
  if (params.glitch_spacing_factor > 0.0) {
    GlitchParams gp;
    gp.spacing_factor = params.glitch_spacing_factor;
    gp.spread_factor = params.glitch_spread_factor;
    gp.min_segment_frames = params.min_segment_frames;
    f.segments = SplitGlitches(std::move(f.segments), tracks, px_distance, gp, &f.glitches);
    if (f.segments.empty()) {
      return MakeError(ErrorCode::kInfeasible,
                       "every tracked point was cut as a tracking glitch; raise "
                       "plan.glitch_spacing_factor or set it to 0");
    }
  }
  if (progress.IsCancelled()) return MakeError(ErrorCode::kCancelled, "planning cancelled");

  // Close pairs: pushed apart to the separation ellipse (the envelope with a margin, at least
  // close_pair_fraction x the spacing), in image axes: x is world x; y is world z on a vertical
  // plane (the downwash axis), world y on a horizontal one.
  {
    constexpr double kEnvelopeMargin = 1.1;
    const double separation_m = params.close_pair_fraction * s * px_distance;
    const double env_y =
        f.plane == ShowPlane::kVertical ? preset.envelope_z_m : preset.envelope_xy_m;
    const Eigen::Vector2d radii_m(std::max(kEnvelopeMargin * preset.envelope_xy_m, separation_m),
                                  std::max(kEnvelopeMargin * env_y, separation_m));
    SeparateClosePairs(f.segments, radii_m / s, s, &f.separation);
  }
  first = std::numeric_limits<int>::max();
  last = std::numeric_limits<int>::min();
  for (const auto& seg : f.segments) {
    first = std::min(first, seg.start_frame);
    last = std::max(last, seg.start_frame + seg.frame_count - 1);
  }
  f.first_frame = first;
  bound_box();
  progress.Report(0.6, "scaled and separated");

  // Projection (DESIGN.md §5). Vertical: image right -> +x, image up -> +z, the image bottom at
  // `altitude`, the plane at y = the preset's plane offset (0 when its own plane is horizontal).
  // Horizontal: image right -> +x, image up -> +y, at z = altitude.
  const Eigen::Vector2d centre = 0.5 * (lo + hi);
  const Eigen::Vector3d vc = vol.center();
  if (f.plane == ShowPlane::kVertical) {
    const double plane_y =
        preset.default_plane == ShowPlane::kVertical ? preset.plane_offset_m : vc.y();
    f.linear << s, 0.0, 0.0, 0.0, 0.0, -s;
    f.offset = Eigen::Vector3d(vc.x() - s * centre.x(), plane_y, altitude + s * hi.y());
    f.depth_axis = Eigen::Vector3d::UnitY();
  } else {
    f.linear << s, 0.0, 0.0, -s, 0.0, 0.0;
    f.offset = Eigen::Vector3d(vc.x() - s * centre.x(), vc.y() + s * centre.y(), altitude);
    f.depth_axis = Eigen::Vector3d::UnitZ();
  }

  // Tempo: the formation's largest motion per video instant (metres per frame), then the warp.
  constexpr int kTempoSamplesPerFrame = 4;
  const int tempo_count = (last - first) * kTempoSamplesPerFrame + 1;
  std::vector<MotionSample> motion(static_cast<std::size_t>(tempo_count));
  tbb::parallel_for(0, tempo_count, [&](int k) {
    const double u = first + static_cast<double>(k) / kTempoSamplesPerFrame;
    MotionSample m;
    for (const auto& seg : f.segments) {
      if (u < seg.start_frame || u > seg.start_frame + seg.frame_count - 1) continue;
      const Eigen::Vector3d v = f.linear * seg.spline.Evaluate(u, 1);
      m.speed_mpf = std::max(m.speed_mpf, v.norm());
      m.vertical_speed_mpf = std::max(m.vertical_speed_mpf, std::abs(v.z()));
      m.accel_mpf2 = std::max(m.accel_mpf2, (f.linear * seg.spline.Evaluate(u, 2)).norm());
    }
    motion[static_cast<std::size_t>(k)] = m;
  });
  const Limits segment_limits{params.segment_speed_factor * preset.max_speed_mps,
                              params.segment_speed_factor * preset.max_vertical_speed_mps,
                              params.segment_accel_factor * preset.max_accel_mps2};
  TempoLimits tempo_limits;
  tempo_limits.speed_mps = segment_limits.speed_mps;
  tempo_limits.vertical_speed_mps = segment_limits.vertical_speed_mps;
  tempo_limits.accel_mps2 = segment_limits.accel_mps2;
  tempo_limits.max_rate_fps = tracks.fps;
  tempo_limits.min_rate_fps = params.max_slowdown > 0.0 ? tracks.fps / params.max_slowdown : 0.0;
  tempo_limits.max_log_rate_change_per_s = params.tempo_change_per_s;
  auto tempo = PlanTempo(motion, kTempoSamplesPerFrame, first, last, tempo_limits);
  if (!tempo) return tl::unexpected<Error>(tempo.error().WithContext("plan tempo"));

  // The tempo bound: the uniform time scale at the preset's full limits.
  double bound_tau = 0.0;
  for (const MotionSample& m : motion) {
    bound_tau = std::max({bound_tau, m.speed_mpf / preset.max_speed_mps,
                          m.vertical_speed_mpf / preset.max_vertical_speed_mps,
                          std::sqrt(m.accel_mpf2 / preset.max_accel_mps2)});
  }
  f.tempo_bound_s = (last - first) * bound_tau;

  // Exact check of the warped formation (between the samples and knots), then one uniform
  // stretch for whatever exceeds the limits.
  TimeWarp warp = std::move(tempo->warp);
  std::vector<double> excess(f.segments.size(), 0.0);
  tbb::parallel_for(std::size_t{0}, f.segments.size(), [&](std::size_t i) {
    const auto& seg = f.segments[i];
    double worst = 0.0;
    constexpr int kChecksPerFrame = 8;
    const double t0 = warp.TimeAtFrame(seg.start_frame);
    const double t1 = warp.TimeAtFrame(seg.start_frame + seg.frame_count - 1);
    const int checks = std::max(1, (seg.frame_count - 1) * kChecksPerFrame);
    for (int c = 0; c <= checks; ++c) {
      const WarpState w = warp.At(t0 + (t1 - t0) * c / checks);
      const double u = std::clamp(w.frame, static_cast<double>(seg.start_frame),
                                  static_cast<double>(seg.start_frame + seg.frame_count - 1));
      const Eigen::Vector3d d1 = f.linear * seg.spline.Evaluate(u, 1);
      const Eigen::Vector3d v = d1 * w.rate_fps;
      const Eigen::Vector3d a =
          f.linear * seg.spline.Evaluate(u, 2) * w.rate_fps * w.rate_fps + d1 * w.rate_change_fps2;
      worst = std::max({worst, v.norm() / segment_limits.speed_mps,
                        std::abs(v.z()) / segment_limits.vertical_speed_mps,
                        std::sqrt(a.norm() / segment_limits.accel_mps2)});
    }
    excess[i] = worst;
  });
  const double stretch = std::max(1.0, *std::max_element(excess.begin(), excess.end()));
  if (stretch > 1.0) warp = warp.Scaled(stretch);
  f.warp = std::move(warp);
  f.fps = tracks.fps;
  f.tempo_binding = tempo->binding;
  f.slowest_frame = tempo->slowest_frame;
  f.slowest_rate_fps = tempo->slowest_rate_fps / stretch;
  f.duration_s = f.warp.Duration();
  f.frame_duration_s = last > first ? f.duration_s / (last - first) : 1.0 / tracks.fps;
  for (auto& seg : f.segments) {
    seg.start_s = f.warp.TimeAtFrame(seg.start_frame);
    seg.end_s = f.warp.TimeAtFrame(seg.start_frame + seg.frame_count - 1);
  }
  progress.Report(1.0, "preprocessed");
  return f;
}

Expected<Allocation> AllocateFormation(const Formation& formation, int drone_count,
                                       const VehiclePreset& preset, const PlanParams& params) {
  AllocationParams ap;
  ap.align_weight = params.align_weight;
  ap.candidates_per_end = params.transition_candidates;
  ap.transition_limits = {params.transition_speed_factor * preset.max_speed_mps,
                          params.transition_speed_factor * preset.max_vertical_speed_mps,
                          params.transition_accel_factor * preset.max_accel_mps2};
  return AllocateDrones(formation.Ends(), drone_count, ap);
}

namespace {

struct Piece {
  double t0 = 0.0;
  double t1 = 0.0;
  Quintic q;  // local time tau = t - t0
  FlightPhase phase = FlightPhase::kGround;
};

Eigen::Vector3d EvaluatePieces(const std::vector<Piece>& pieces, double t) {
  auto it = std::upper_bound(pieces.begin(), pieces.end(), t,
                             [](double x, const Piece& p) { return x < p.t1; });
  if (it == pieces.end()) --it;
  return it->q.Evaluate(std::clamp(t, it->t0, it->t1) - it->t0);
}

Quintic ConstantQuintic(const Eigen::Vector3d& p, double duration) {
  Quintic q;
  q.duration_s = duration;
  q.c.fill(Eigen::Vector3d::Zero());
  q.c[0] = p;
  return q;
}

// Consecutive transition pieces from t0 (TransitionQuintics).
std::vector<Piece> TransitionPieces(const std::vector<Quintic>& quintics, double t0) {
  std::vector<Piece> out;
  double t = t0;
  for (const Quintic& q : quintics) {
    out.push_back(Piece{t, t + q.duration_s, q, FlightPhase::kTransition});
    t += q.duration_s;
  }
  return out;
}

// Adds a rest-to-rest depth profile (0 -> d -> 0 along `axis`) to the base transition pieces,
// cutting them where the bump's rise / hold / fall pieces begin and end; the bump's value,
// velocity and acceleration vanish at both ends, so the transition stays C^2 with its neighbours.
std::vector<Piece> BumpedTransition(const std::vector<Piece>& base, double depth,
                                    const Eigen::Vector3d& axis, double bump_speed,
                                    double bump_accel) {
  if (std::abs(depth) < 1e-3) return base;
  const double t0 = base.front().t0;
  const double total = base.back().t1 - t0;
  const double rise = RestToRestDuration(depth, bump_speed, bump_accel);
  std::vector<double> bump_cuts;                  // relative to t0
  std::vector<std::pair<double, double>> levels;  // depth at the start and end of each piece
  if (2.0 * rise >= total) {
    bump_cuts = {0.0, 0.5 * total, total};
    levels = {{0.0, depth}, {depth, 0.0}};
  } else {
    bump_cuts = {0.0, rise, total - rise, total};
    levels = {{0.0, depth}, {depth, depth}, {depth, 0.0}};
  }
  std::vector<Quintic> bumps;
  for (std::size_t i = 0; i + 1 < bump_cuts.size(); ++i) {
    State3 a;
    State3 b;
    a.p = levels[i].first * axis;
    b.p = levels[i].second * axis;
    bumps.push_back(QuinticHermite(a, b, bump_cuts[i + 1] - bump_cuts[i]));
  }
  // Every cut of the base and of the bump, in absolute time.
  std::vector<double> cuts;
  for (const Piece& p : base) cuts.push_back(p.t0);
  for (double c : bump_cuts) cuts.push_back(t0 + c);
  cuts.push_back(base.back().t1);
  std::sort(cuts.begin(), cuts.end());
  cuts.erase(std::unique(cuts.begin(), cuts.end(),
                         [](double x, double y) { return std::abs(x - y) < 1e-6; }),
             cuts.end());
  std::vector<Piece> out;
  std::size_t bi = 0;  // base piece
  std::size_t ki = 0;  // bump piece
  for (std::size_t i = 0; i + 1 < cuts.size(); ++i) {
    const double c0 = cuts[i];
    const double c1 = i + 2 == cuts.size() ? base.back().t1 : cuts[i + 1];
    const double mid = 0.5 * (c0 + c1);
    while (bi + 1 < base.size() && mid >= base[bi].t1) ++bi;
    while (ki + 1 < bumps.size() && mid - t0 >= bump_cuts[ki + 1]) ++ki;
    Quintic q = base[bi].q.Shifted(c0 - base[bi].t0, c1 - c0);
    const Quintic bump = bumps[ki].Shifted(c0 - t0 - bump_cuts[ki], c1 - c0);
    for (std::size_t k = 0; k < 6; ++k) q.c[k] += bump.c[k];
    out.push_back(Piece{c0, c1, q, FlightPhase::kTransition});
  }
  return out;
}

PositionFn FnOf(const std::vector<Piece>& pieces) {
  return [&pieces](double t) { return EvaluatePieces(pieces, t); };
}

Rgb Scale(const Rgb& c, double f) {
  Rgb out;
  for (std::size_t i = 0; i < 3; ++i) {
    out[i] = static_cast<std::uint8_t>(std::lround(std::clamp(c[i] * f, 0.0, 255.0)));
  }
  return out;
}

}  // namespace

Expected<PlanResult> AssembleShow(const Formation& formation, const Allocation& allocation,
                                  int fleet_drones, const VehiclePreset& preset,
                                  const PlanParams& params, const Progress& progress) {
  const int used = static_cast<int>(allocation.drones.size());
  if (fleet_drones < used) {
    return MakeError(ErrorCode::kInvalidArgument, "the allocation needs " + std::to_string(used) +
                                                      " drones, the fleet has " +
                                                      std::to_string(fleet_drones));
  }
  PlanResult result;
  PlanSummary& sum = result.summary;
  sum.fleet_drones = fleet_drones;
  sum.drones_used = used;
  sum.drone_deficit = allocation.drone_deficit;
  sum.segments_kept = static_cast<int>(formation.segments.size());
  sum.segments_in = sum.segments_kept + formation.dropped_segments;
  sum.metres_per_pixel = formation.metres_per_pixel;
  const double tau = formation.frame_duration_s;
  const Limits to_limits{params.takeoff_speed_factor * preset.max_speed_mps,
                         params.takeoff_speed_factor * preset.max_vertical_speed_mps,
                         params.takeoff_accel_factor * preset.max_accel_mps2};

  // Pads: a square grid on z = 0.
  const int side = std::max(1, static_cast<int>(std::ceil(std::sqrt(std::max(1, fleet_drones)))));
  const int pad_count = side * side;
  std::vector<Eigen::Vector3d> pads(static_cast<std::size_t>(pad_count));
  Eigen::Vector2d lo = Eigen::Vector2d::Constant(std::numeric_limits<double>::infinity());
  Eigen::Vector2d hi = -lo;
  for (int i = 0; i < static_cast<int>(formation.segments.size()); ++i) {
    const auto& seg = formation.segments[static_cast<std::size_t>(i)];
    for (double t : {seg.start_s, 0.5 * (seg.start_s + seg.end_s), seg.end_s}) {
      const Eigen::Vector3d p = formation.StateAt(i, t).p;
      lo = lo.cwiseMin(p.head<2>());
      hi = hi.cwiseMax(p.head<2>());
    }
  }
  const double spacing = preset.pad_spacing_m;
  const double half = 0.5 * (side - 1) * spacing;
  for (int r = 0; r < side; ++r) {
    for (int c = 0; c < side; ++c) {
      Eigen::Vector3d p;
      if (formation.plane == ShowPlane::kVertical) {
        p = {0.5 * (lo.x() + hi.x()) - half + c * spacing,
             formation.offset.y() + params.pad_margin_m + r * spacing, 0.0};
      } else {
        p = {0.5 * (lo.x() + hi.x()) - half + c * spacing,
             0.5 * (lo.y() + hi.y()) - half + r * spacing, 0.0};
      }
      pads[static_cast<std::size_t>(r * side + c)] = p;
    }
  }

  // Pad assignment (Hungarian): urgency-weighted ground distances to the first and last point.
  struct DroneInfo {
    std::vector<int> segs;
    State3 first;
    State3 last;
    double first_s = 0.0;
    double last_s = 0.0;
    int pad = -1;
  };
  std::vector<DroneInfo> info(static_cast<std::size_t>(used));
  for (int d = 0; d < used; ++d) {
    auto& di = info[static_cast<std::size_t>(d)];
    di.segs = allocation.drones[static_cast<std::size_t>(d)];
    const int a = di.segs.front();
    const int b = di.segs.back();
    di.first_s = formation.segments[static_cast<std::size_t>(a)].start_s;
    di.last_s = formation.segments[static_cast<std::size_t>(b)].end_s;
    di.first = formation.StateAt(a, di.first_s);
    di.last = formation.StateAt(b, di.last_s);
  }
  {
    std::vector<double> cost(static_cast<std::size_t>(used) * static_cast<std::size_t>(pad_count));
    tbb::parallel_for(0, used, [&](int d) {
      const auto& di = info[static_cast<std::size_t>(d)];
      const double w_to = (formation.duration_s - di.first_s) / tau + 1.0;
      const double w_land = di.last_s / tau + 1.0;
      for (int p = 0; p < pad_count; ++p) {
        const Eigen::Vector2d pad = pads[static_cast<std::size_t>(p)].head<2>();
        cost[static_cast<std::size_t>(d) * static_cast<std::size_t>(pad_count) +
             static_cast<std::size_t>(p)] = w_to * (di.first.p.head<2>() - pad).norm() +
                                            w_land * (di.last.p.head<2>() - pad).norm();
      }
    });
    const std::vector<int> assignment = SolveAssignment(cost, used, pad_count);
    for (int d = 0; d < used; ++d) {
      info[static_cast<std::size_t>(d)].pad = assignment[static_cast<std::size_t>(d)];
    }
  }
  progress.Report(0.2, "pads assigned");

  // Nominal takeoff and landing durations fix the lead-in and lead-out.
  // A takeoff is a vertical ascent from the pad to `clearance`, a rest-to-rest traverse at that
  // height to `entry`, and an entry quintic from rest at `entry` into the first segment's state;
  // a landing is the mirror image. The entry point lies behind the target along its velocity by
  // the distance a start from rest covers at constant acceleration (v T / 2), so the entry is
  // nearly straight: one quintic from rest at the pad's column to a moving target swings far
  // off the chord on a long approach (measured: 1.3 m below the ground on the 500-drone whale,
  // whose rising points are entered 9 m in front of their pads).
  struct Manoeuvre {
    double ascent_s = 0.0;
    double traverse_s = 0.0;
    double approach_s = 0.0;  // the entry (takeoff) or exit (landing) quintic
    Eigen::Vector3d clearance = Eigen::Vector3d::Zero();
    Eigen::Vector3d entry = Eigen::Vector3d::Zero();
  };
  std::vector<Manoeuvre> takeoff(static_cast<std::size_t>(used));
  std::vector<Manoeuvre> landing(static_cast<std::size_t>(used));
  const double vz_to = std::min(to_limits.speed_mps, to_limits.vertical_speed_mps);
  // The entry (exit) quintic between rest at `entry` and `target`, and its duration.
  auto entry_duration = [&](const Eigen::Vector3d& entry, const State3& target, bool is_takeoff) {
    State3 rest;
    rest.p = entry;
    return is_takeoff ? MinimumQuinticDuration(rest, target, to_limits)
                      : MinimumQuinticDuration(target, rest, to_limits);
  };
  // The ascent and the traverse move at a share of the manoeuvre limits (a gentle lift-off: the
  // safety filter's path through its 8 Hz waypoints rings below the floor after a brisk one), and
  // the traverse starts after a hover of
  // kHoverS at the top of the ascent: the safety filter's MPC sees the whole takeoff within its
  // 6 s horizon and cuts the corner between the ascent and a brisk traverse, which on the
  // 500-drone whale slid a drone still on its pad 5 cm along the floor (its path then dipped
  // 1.1 mm into the ground, and the export refused it).
  constexpr double kTraverseShare = 0.5;
  constexpr double kHoverS = 1.0;
  // Traverses run at least two envelope heights above the pads, clear of the drones that still
  // sit on them (a lower one made the safety filter push a grounded neighbour along the floor).
  const double clearance_floor = 2.0 * preset.envelope_z_m;
  auto plan_manoeuvre = [&](const Eigen::Vector3d& pad, const State3& target, bool is_takeoff,
                            double layer) {
    Manoeuvre m;
    const double sign = is_takeoff ? -1.0 : 1.0;
    m.entry = target.p + Eigen::Vector3d(0.0, 0.0, layer);
    for (int pass = 0; pass < 2; ++pass) {
      m.approach_s = entry_duration(m.entry, target, is_takeoff);
      m.entry = target.p + sign * 0.5 * target.v * m.approach_s + Eigen::Vector3d(0.0, 0.0, layer);
      m.entry.z() = std::max(m.entry.z(), pad.z() + clearance_floor);
    }
    m.approach_s = entry_duration(m.entry, target, is_takeoff);
    m.clearance = Eigen::Vector3d(pad.x(), pad.y(), m.entry.z());
    m.ascent_s = RestToRestDuration(m.clearance.z() - pad.z(), kTraverseShare * vz_to,
                                    kTraverseShare * to_limits.accel_mps2);
    m.traverse_s =
        RestToRestDuration((m.entry - m.clearance).norm(), kTraverseShare * to_limits.speed_mps,
                           kTraverseShare * to_limits.accel_mps2);
    return m;
  };
  tbb::parallel_for(0, used, [&](int d) {
    const auto& di = info[static_cast<std::size_t>(d)];
    const Eigen::Vector3d pad = pads[static_cast<std::size_t>(di.pad)];
    takeoff[static_cast<std::size_t>(d)] = plan_manoeuvre(pad, di.first, true, 0.0);
    landing[static_cast<std::size_t>(d)] = plan_manoeuvre(pad, di.last, false, 0.0);
  });
  // Room for the slowest and highest stagger variant (see build_manoeuvre below).
  const double reserve =
      params.stagger_max_steps * params.stagger_step_s +
      RestToRestDuration(2.0 * params.conflict_envelope_scale * preset.envelope_z_m *
                             ((params.stagger_max_steps + 1) / 2),
                         std::min(to_limits.speed_mps, to_limits.vertical_speed_mps),
                         to_limits.accel_mps2);
  double lead = 0.0;
  double tail = 0.0;
  for (int d = 0; d < used; ++d) {
    const auto& di = info[static_cast<std::size_t>(d)];
    const auto& t = takeoff[static_cast<std::size_t>(d)];
    const auto& l = landing[static_cast<std::size_t>(d)];
    lead = std::max(lead, t.ascent_s + kHoverS + t.traverse_s + t.approach_s - di.first_s);
    tail = std::max(tail, di.last_s + l.approach_s + l.traverse_s + kHoverS + l.ascent_s -
                              formation.duration_s);
  }
  lead += reserve;
  tail += reserve;
  const double show_end = lead + formation.duration_s + tail;

  // Committed trajectories start with every segment: between two video frames the warped
  // segment is the quintic Hermite interpolant of its exact states at both frames, so pieces
  // meet C^2 (a uniform warp reproduces the spline's cubic exactly).
  auto segment_time = [&](int seg, int i) {
    const auto& s = formation.segments[static_cast<std::size_t>(seg)];
    return lead + formation.warp.TimeAtFrame(s.start_frame + i);
  };
  auto segment_pieces = [&](int seg) {
    const auto& s = formation.segments[static_cast<std::size_t>(seg)];
    std::vector<Piece> out;
    State3 from = formation.StateAt(seg, s.start_s);
    for (int i = 0; i < s.spline.PieceCount(); ++i) {
      Piece p;
      p.t0 = segment_time(seg, i);
      p.t1 = segment_time(seg, i + 1);
      p.phase = FlightPhase::kActive;
      const State3 to = formation.StateAt(seg, p.t1 - lead);
      p.q = QuinticHermite(from, to, p.t1 - p.t0);
      out.push_back(p);
      from = to;
    }
    return out;
  };
  const Eigen::Vector3d envelope = params.conflict_envelope_scale * preset.Envelope();
  const bool check = params.conflict_envelope_scale > 0.0;
  ConflictIndex index(fleet_drones, show_end, params.conflict_sample_s,
                      envelope.cwiseMax(Eigen::Vector3d::Constant(1e-6)));
  std::vector<std::vector<std::vector<Piece>>> seg_pieces(static_cast<std::size_t>(used));
  for (int d = 0; d < used; ++d) {
    for (int seg : info[static_cast<std::size_t>(d)].segs) {
      seg_pieces[static_cast<std::size_t>(d)].push_back(segment_pieces(seg));
      const auto& pieces = seg_pieces[static_cast<std::size_t>(d)].back();
      if (check) index.Commit(d, pieces.front().t0, pieces.back().t1, FnOf(pieces));
    }
  }
  progress.Report(0.3, "segments committed");

  auto report_conflict = [&](const char* what, int drone, const Conflict& c) {
    ++sum.residual_conflicts;
    result.diagnostics.push_back(Diagnostic{
        Severity::kWarning, "plan.residual-conflict", drone, c.time_s,
        std::string(what) + " of drone " + std::to_string(drone) +
            " stays within the planning envelope of drone " + std::to_string(c.other_drone) +
            " (normalised distance " + Metres(c.normalised_distance) + ") at t = " +
            Metres(c.time_s) + " s before the time stretch; the safety filter must resolve it"});
  };

  // Transitions, shortest first, with depth bumps on conflict.
  struct Task {
    int drone;
    int gap;  // between segs[gap] and segs[gap + 1]
    double duration;
  };
  std::vector<Task> tasks;
  for (int d = 0; d < used; ++d) {
    const auto& segs = info[static_cast<std::size_t>(d)].segs;
    for (int g = 0; g + 1 < static_cast<int>(segs.size()); ++g) {
      const double t0 = segment_time(
          segs[static_cast<std::size_t>(g)],
          formation.segments[static_cast<std::size_t>(segs[static_cast<std::size_t>(g)])]
                  .frame_count -
              1);
      const double t1 = segment_time(segs[static_cast<std::size_t>(g + 1)], 0);
      tasks.push_back({d, g, t1 - t0});
    }
  }
  std::stable_sort(tasks.begin(), tasks.end(),
                   [](const Task& a, const Task& b) { return a.duration < b.duration; });
  sum.transitions = static_cast<int>(tasks.size());
  std::vector<std::vector<std::vector<Piece>>> transitions(static_cast<std::size_t>(used));
  for (int d = 0; d < used; ++d) {
    const auto n = info[static_cast<std::size_t>(d)].segs.size();
    transitions[static_cast<std::size_t>(d)].resize(n > 0 ? n - 1 : 0);
  }
  const Limits transition_limits{params.transition_speed_factor * preset.max_speed_mps,
                                 params.transition_speed_factor * preset.max_vertical_speed_mps,
                                 params.transition_accel_factor * preset.max_accel_mps2};
  const double bump_v = 0.25 * preset.max_speed_mps;
  const double bump_a = 0.25 * preset.max_accel_mps2;
  for (std::size_t ti = 0; ti < tasks.size(); ++ti) {
    const Task& task = tasks[ti];
    const auto& di = info[static_cast<std::size_t>(task.drone)];
    const int a = di.segs[static_cast<std::size_t>(task.gap)];
    const int b = di.segs[static_cast<std::size_t>(task.gap + 1)];
    const double t0 =
        segment_time(a, formation.segments[static_cast<std::size_t>(a)].frame_count - 1);
    const double t1 = segment_time(b, 0);
    const State3 from = formation.StateAt(a, formation.segments[static_cast<std::size_t>(a)].end_s);
    const State3 to = formation.StateAt(b, formation.segments[static_cast<std::size_t>(b)].start_s);
    std::vector<Piece> base =
        TransitionPieces(TransitionQuintics(from, to, t1 - t0, transition_limits), t0);
    base.back().t1 = t1;
    std::vector<int> boundary;
    if (check) {
      boundary = index.ConflictsAt(task.drone, t0, from.p);
      const auto at_end = index.ConflictsAt(task.drone, t1, to.p);
      boundary.insert(boundary.end(), at_end.begin(), at_end.end());
      std::sort(boundary.begin(), boundary.end());
      boundary.erase(std::unique(boundary.begin(), boundary.end()), boundary.end());
      sum.formation_conflicts_ignored += static_cast<int>(boundary.size());
    }
    std::vector<Piece> chosen;
    std::optional<Conflict> first_conflict;
    for (int attempt = 0; attempt <= params.bump_max_tries; ++attempt) {
      // Depths 0, +1, -1, +2, -2, ... steps (the sign order alternates between tasks).
      const int magnitude = (attempt + 1) / 2;
      double sign = attempt % 2 == 1 ? 1.0 : -1.0;
      if (ti % 2 == 1) sign = -sign;
      const double depth = sign * magnitude * params.bump_step_m;
      std::vector<Piece> candidate =
          BumpedTransition(base, depth, formation.depth_axis, bump_v, bump_a);
      const auto conflict =
          check ? index.FirstConflict(task.drone, t0, t1, FnOf(candidate), boundary) : std::nullopt;
      if (!conflict) {
        chosen = std::move(candidate);
        if (attempt > 0) ++sum.bumped_transitions;
        break;
      }
      if (attempt == 0) first_conflict = conflict;
    }
    if (chosen.empty()) {
      chosen = base;
      report_conflict("the transition", task.drone, *first_conflict);
    }
    if (check) index.Commit(task.drone, t0, t1, FnOf(chosen));
    transitions[static_cast<std::size_t>(task.drone)][static_cast<std::size_t>(task.gap)] =
        std::move(chosen);
    if ((ti & 63) == 0 && progress.IsCancelled()) {
      return MakeError(ErrorCode::kCancelled, "planning cancelled");
    }
  }
  progress.Report(0.6, "transitions inserted");

  // Takeoffs then landings, staggered where they conflict.
  std::vector<std::vector<Piece>> takeoff_pieces(static_cast<std::size_t>(used));
  std::vector<std::vector<Piece>> landing_pieces(static_cast<std::size_t>(used));
  // Variant k of a takeoff (landing) staggers it: the approach (departure) quintic takes
  // k * stagger_step_s longer, starting earlier (ending later), which changes when the drone
  // passes its neighbours; odd variants also climb ((k + 1) / 2) layers above the target
  // altitude first (a layer is twice the planning envelope's z semi-axis), so the approach runs
  // above the drones that approach at their own altitude. The reserve in the lead-in and lead-out
  // makes room for the slower variants; a variant that would start before t = 0 or end after the
  // show is skipped.
  const double layer_m = 2.0 * envelope.z();
  auto build_manoeuvre = [&](int d, int variant, bool is_takeoff) -> std::vector<Piece> {
    const auto& di = info[static_cast<std::size_t>(d)];
    const Eigen::Vector3d pad = pads[static_cast<std::size_t>(di.pad)];
    const double extra = variant * params.stagger_step_s;
    const double layer = (variant % 2 == 1) ? layer_m * ((variant + 1) / 2) : 0.0;
    const State3& target = is_takeoff ? di.first : di.last;
    const Manoeuvre m = layer > 0.0 ? plan_manoeuvre(pad, target, is_takeoff, layer)
                                    : (is_takeoff ? takeoff : landing)[static_cast<std::size_t>(d)];
    State3 ground;
    ground.p = pad;
    State3 clear;
    clear.p = m.clearance;
    State3 entry;
    entry.p = m.entry;
    // The stagger slows the traverse.
    const double traverse = m.traverse_s + extra;
    std::vector<Piece> out;
    // A traverse of zero length (the entry right above the pad) has no piece.
    auto push = [&out](double t0, double t1, const State3& a, const State3& b, FlightPhase phase) {
      if (t1 - t0 > 1e-9) out.push_back(Piece{t0, t1, QuinticHermite(a, b, t1 - t0), phase});
    };
    if (is_takeoff) {
      const double arrive = segment_time(di.segs.front(), 0);
      const double t_entry = arrive - m.approach_s;
      const double t_traverse = t_entry - traverse;
      const double t_hover = t_traverse - kHoverS;
      const double t_begin = t_hover - m.ascent_s;
      if (t_begin < 0.0) return {};
      push(t_begin, t_hover, ground, clear, FlightPhase::kTakeoff);
      push(t_hover, t_traverse, clear, clear, FlightPhase::kTakeoff);
      push(t_traverse, t_entry, clear, entry, FlightPhase::kTakeoff);
      push(t_entry, arrive, entry, target, FlightPhase::kTakeoff);
    } else {
      const int last_seg = di.segs.back();
      const double leave = segment_time(
          last_seg, formation.segments[static_cast<std::size_t>(last_seg)].frame_count - 1);
      const double t_traverse = leave + m.approach_s;
      const double t_hover = t_traverse + traverse;
      const double t_descend = t_hover + kHoverS;
      const double t_end = t_descend + m.ascent_s;
      if (t_end > show_end) return {};
      push(leave, t_traverse, target, entry, FlightPhase::kLanding);
      push(t_traverse, t_hover, entry, clear, FlightPhase::kLanding);
      push(t_hover, t_descend, clear, clear, FlightPhase::kLanding);
      push(t_descend, t_end, clear, ground, FlightPhase::kLanding);
    }
    return out;
  };
  for (int pass = 0; pass < 2; ++pass) {
    std::vector<int> order(static_cast<std::size_t>(used));
    std::iota(order.begin(), order.end(), 0);
    std::stable_sort(order.begin(), order.end(), [&](int x, int y) {
      const auto& a = info[static_cast<std::size_t>(x)];
      const auto& b = info[static_cast<std::size_t>(y)];
      return pass == 0 ? a.first_s < b.first_s : a.last_s < b.last_s;
    });
    for (int d : order) {
      std::vector<Piece> chosen;
      std::optional<Conflict> first_conflict;
      std::vector<int> boundary;
      if (check) {
        const auto& di = info[static_cast<std::size_t>(d)];
        boundary =
            pass == 0
                ? index.ConflictsAt(d, segment_time(di.segs.front(), 0), di.first.p)
                : index.ConflictsAt(
                      d,
                      segment_time(
                          di.segs.back(),
                          formation.segments[static_cast<std::size_t>(di.segs.back())].frame_count -
                              1),
                      di.last.p);
        sum.formation_conflicts_ignored += static_cast<int>(boundary.size());
      }
      for (int k = 0; k <= params.stagger_max_steps; ++k) {
        std::vector<Piece> candidate = build_manoeuvre(d, k, pass == 0);
        if (candidate.empty()) continue;
        const auto conflict =
            check ? index.FirstConflict(d, candidate.front().t0, candidate.back().t1,
                                        FnOf(candidate), boundary)
                  : std::nullopt;
        if (!conflict) {
          chosen = std::move(candidate);
          if (k > 0) ++(pass == 0 ? sum.staggered_takeoffs : sum.staggered_landings);
          break;
        }
        if (k == 0) first_conflict = conflict;
      }
      if (chosen.empty()) {
        chosen = build_manoeuvre(d, 0, pass == 0);
        if (first_conflict) {
          report_conflict(pass == 0 ? "the takeoff" : "the landing", d, *first_conflict);
        }
      }
      if (check) index.Commit(d, chosen.front().t0, chosen.back().t1, FnOf(chosen));
      (pass == 0 ? takeoff_pieces : landing_pieces)[static_cast<std::size_t>(d)] =
          std::move(chosen);
    }
  }
  progress.Report(0.8, "takeoffs and landings checked");

  // Per-drone paths, phases and LEDs. Used drones get pads by assignment; spares the rest.
  std::vector<int> pad_of(static_cast<std::size_t>(fleet_drones), -1);
  std::vector<char> pad_taken(static_cast<std::size_t>(pad_count), 0);
  for (int d = 0; d < used; ++d) {
    pad_of[static_cast<std::size_t>(d)] = info[static_cast<std::size_t>(d)].pad;
    pad_taken[static_cast<std::size_t>(info[static_cast<std::size_t>(d)].pad)] = 1;
  }
  {
    int next_pad = 0;
    for (int d = used; d < fleet_drones; ++d) {
      while (pad_taken[static_cast<std::size_t>(next_pad)]) ++next_pad;
      pad_of[static_cast<std::size_t>(d)] = next_pad;
      pad_taken[static_cast<std::size_t>(next_pad)] = 1;
    }
  }
  Show& show = result.plan.show;
  show.vehicle_preset = preset.name;
  show.plane = formation.plane;
  show.duration_s = show_end;
  show.drones.resize(static_cast<std::size_t>(fleet_drones));
  const int smooth = params.led_smoothing_frames;
  tbb::parallel_for(0, fleet_drones, [&](int d) {
    DroneTrack& track = show.drones[static_cast<std::size_t>(d)];
    track.pad_m = pads[static_cast<std::size_t>(pad_of[static_cast<std::size_t>(d)])];
    std::vector<Piece> pieces;
    if (d >= used) {
      pieces.push_back(
          Piece{0.0, show_end, ConstantQuintic(track.pad_m, show_end), FlightPhase::kGround});
    } else {
      const auto& di = info[static_cast<std::size_t>(d)];
      const auto& to = takeoff_pieces[static_cast<std::size_t>(d)];
      const auto& la = landing_pieces[static_cast<std::size_t>(d)];
      if (to.front().t0 > 0.0) {
        pieces.push_back(Piece{0.0, to.front().t0, ConstantQuintic(track.pad_m, to.front().t0),
                               FlightPhase::kGround});
      }
      pieces.insert(pieces.end(), to.begin(), to.end());
      for (std::size_t g = 0; g < di.segs.size(); ++g) {
        const auto& sp = seg_pieces[static_cast<std::size_t>(d)][g];
        pieces.insert(pieces.end(), sp.begin(), sp.end());
        if (g + 1 < di.segs.size()) {
          const auto& tr = transitions[static_cast<std::size_t>(d)][g];
          pieces.insert(pieces.end(), tr.begin(), tr.end());
        }
      }
      pieces.insert(pieces.end(), la.begin(), la.end());
      if (la.back().t1 < show_end) {
        pieces.push_back(Piece{la.back().t1, show_end,
                               ConstantQuintic(track.pad_m, show_end - la.back().t1),
                               FlightPhase::kGround});
      }
    }
    // Drop empty pieces (a zero hold or a drone that leaves at t = 0).
    std::vector<Piece> kept;
    for (auto& p : pieces) {
      if (p.t1 - p.t0 > 1e-9) kept.push_back(std::move(p));
    }
    std::vector<double> breakpoints;
    std::vector<double> coefficients;
    breakpoints.reserve(kept.size() + 1);
    coefficients.reserve(kept.size() * 18);
    for (std::size_t i = 0; i < kept.size(); ++i) {
      breakpoints.push_back(kept[i].t0);
      for (int axis = 0; axis < 3; ++axis) {
        for (std::size_t k = 0; k < 6; ++k) coefficients.push_back(kept[i].q.c[k][axis]);
      }
    }
    breakpoints.push_back(kept.back().t1);
    track.path = PiecewisePolynomial(5, std::move(breakpoints), std::move(coefficients));
    for (const auto& p : kept) {
      if (!track.phases.empty() && track.phases.back().phase == p.phase) {
        track.phases.back().end_s = p.t1;
      } else {
        track.phases.push_back(PhaseSpan{p.t0, p.t1, p.phase});
      }
    }
    // LEDs: the tracked colour on segments (moving average), dim elsewhere, off on the ground.
    auto& keys = track.leds.keyframes;
    keys.push_back({0.0, {0, 0, 0}});
    if (d < used) {
      const auto& di = info[static_cast<std::size_t>(d)];
      const auto& first_seg = formation.segments[static_cast<std::size_t>(di.segs.front())];
      const auto& last_seg = formation.segments[static_cast<std::size_t>(di.segs.back())];
      const double t_up = takeoff_pieces[static_cast<std::size_t>(d)].front().t0;
      keys.push_back({t_up, {0, 0, 0}});
      keys.push_back({t_up, Scale(first_seg.colours.front(), params.led_dim)});
      for (int seg : di.segs) {
        const auto& s = formation.segments[static_cast<std::size_t>(seg)];
        std::vector<Rgb> smoothed(s.colours.size());
        const int n = static_cast<int>(s.colours.size());
        for (int j = 0; j < n; ++j) {
          double acc[3] = {0, 0, 0};
          int count = 0;
          for (int q = std::max(0, j - smooth); q <= std::min(n - 1, j + smooth); ++q) {
            for (std::size_t ch = 0; ch < 3; ++ch)
              acc[ch] += s.colours[static_cast<std::size_t>(q)][ch];
            ++count;
          }
          for (std::size_t ch = 0; ch < 3; ++ch) {
            smoothed[static_cast<std::size_t>(j)][ch] =
                static_cast<std::uint8_t>(std::lround(acc[ch] / count));
          }
        }
        keys.push_back({segment_time(seg, 0), Scale(smoothed.front(), params.led_dim)});
        for (int j = 0; j < n; ++j) {
          keys.push_back({segment_time(seg, j), smoothed[static_cast<std::size_t>(j)]});
        }
        keys.push_back({segment_time(seg, n - 1), Scale(smoothed.back(), params.led_dim)});
      }
      const double t_down = landing_pieces[static_cast<std::size_t>(d)].back().t1;
      keys.push_back({t_down, Scale(last_seg.colours.back(), params.led_dim)});
      keys.push_back({t_down, {0, 0, 0}});
    }
  });
  progress.Report(0.9, "trajectories assembled");

  // Global time reparameterisation: one uniform stretch sigma >= 1 brings the sampled peaks
  // within the final limits (t -> sigma t scales velocity by 1/sigma, acceleration by 1/sigma^2).
  struct PeakAcc {
    double v = 0.0;
    double vz = 0.0;
    double a = 0.0;
  };
  std::vector<PeakAcc> peaks(static_cast<std::size_t>(fleet_drones));
  tbb::parallel_for(0, fleet_drones, [&](int d) {
    const auto& path = show.drones[static_cast<std::size_t>(d)].path;
    PeakAcc p;
    const auto bp = path.Breakpoints();
    for (int i = 0; i < path.PieceCount(); ++i) {
      const double t0 = bp[static_cast<std::size_t>(i)];
      const double t1 = bp[static_cast<std::size_t>(i) + 1];
      constexpr int kSamples = 24;
      for (int k = 0; k <= kSamples; ++k) {
        // Sample just inside the piece so each piece's own polynomial is used.
        const double t =
            t0 + (t1 - t0) * (k == kSamples ? 1.0 - 1e-9 : static_cast<double>(k) / kSamples);
        const Eigen::Vector3d v = path.Evaluate(t, 1);
        p.v = std::max(p.v, v.norm());
        p.vz = std::max(p.vz, std::abs(v.z()));
        p.a = std::max(p.a, path.Evaluate(t, 2).norm());
      }
    }
    peaks[static_cast<std::size_t>(d)] = p;
  });
  PeakAcc peak;
  for (const auto& p : peaks) {
    peak.v = std::max(peak.v, p.v);
    peak.vz = std::max(peak.vz, p.vz);
    peak.a = std::max(peak.a, p.a);
  }
  // A 0.5 % margin covers peaks between the samples.
  constexpr double kSampleMargin = 1.005;
  const double sigma = std::max(
      {1.0, kSampleMargin * peak.v / (params.final_speed_factor * preset.max_speed_mps),
       kSampleMargin * peak.vz / (params.final_speed_factor * preset.max_vertical_speed_mps),
       std::sqrt(kSampleMargin * peak.a / (params.final_accel_factor * preset.max_accel_mps2))});
  sum.time_stretch = sigma;
  sum.peak_speed_mps = peak.v / sigma;
  sum.peak_accel_mps2 = peak.a / (sigma * sigma);
  if (sigma > 1.0) {
    tbb::parallel_for(0, fleet_drones, [&](int d) {
      DroneTrack& track = show.drones[static_cast<std::size_t>(d)];
      std::vector<double> bp(track.path.Breakpoints().begin(), track.path.Breakpoints().end());
      std::vector<double> coef(track.path.Coefficients().begin(), track.path.Coefficients().end());
      for (double& t : bp) t *= sigma;
      for (std::size_t i = 0; i < coef.size(); ++i)
        coef[i] /= std::pow(sigma, static_cast<double>(i % 6));
      track.path = PiecewisePolynomial(5, std::move(bp), std::move(coef));
      for (auto& span : track.phases) {
        span.begin_s *= sigma;
        span.end_s *= sigma;
      }
      for (auto& key : track.leds.keyframes) key.time_s *= sigma;
    });
    show.duration_s *= sigma;
  }
  sum.show_duration_s = show.duration_s;
  result.formation_start_s = lead * sigma;
  sum.formation_duration_s = formation.duration_s * sigma;
  sum.clip_duration_s =
      formation.fps > 0.0
          ? (formation.warp.LastFrame() - formation.warp.FirstFrame()) / formation.fps
          : 0.0;
  sum.target_spacing_m = formation.target_spacing_m;
  sum.median_spacing_m = formation.median_spacing_px * formation.metres_per_pixel;
  sum.scale_set_by = formation.scale_set_by_volume ? "flight volume" : "spacing";
  sum.volume_capacity = formation.volume_capacity;
  sum.glitches = formation.glitches;
  sum.separation = formation.separation;
  sum.tempo_set_by = std::string(TempoConstraintName(formation.tempo_binding));
  sum.tempo_slowest_show_s =
      result.formation_start_s + sigma * formation.TimeOfFrame(formation.slowest_frame);
  sum.tempo_slowest_slowdown =
      formation.slowest_rate_fps > 0.0 ? formation.fps * sigma / formation.slowest_rate_fps : 0.0;
  sum.tempo_bound_s = formation.tempo_bound_s;
  sum.tempo_ratio =
      formation.tempo_bound_s > 0.0 ? sum.formation_duration_s / formation.tempo_bound_s : 0.0;
  {
    const auto& knots = formation.warp.KnotTimes();
    result.plan.time_map.reserve(knots.size());
    for (std::size_t i = 0; i < knots.size(); ++i) {
      result.plan.time_map.push_back(
          {(lead + knots[i]) * sigma,
           static_cast<double>(formation.warp.FirstFrame()) + static_cast<double>(i)});
    }
  }
  result.segment_drone.assign(formation.segments.size(), -1);
  for (int d = 0; d < used; ++d) {
    for (int seg : info[static_cast<std::size_t>(d)].segs) {
      result.segment_drone[static_cast<std::size_t>(seg)] = d;
    }
  }

  // Geofence: breakpoints and piece midpoints inside the preset's flight volume.
  int outside = 0;
  std::optional<Diagnostic> first_outside;
  const Eigen::AlignedBox3d vol = preset.flight_volume_m;
  for (int d = 0; d < fleet_drones; ++d) {
    const auto& path = show.drones[static_cast<std::size_t>(d)].path;
    const auto bp = path.Breakpoints();
    for (int i = 0; i < path.PieceCount(); ++i) {
      const double tm =
          0.5 * (bp[static_cast<std::size_t>(i)] + bp[static_cast<std::size_t>(i) + 1]);
      if (!vol.contains(path.Evaluate(tm))) {
        if (outside++ == 0) {
          first_outside =
              Diagnostic{Severity::kWarning, "plan.geofence", d, tm,
                         "drone " + std::to_string(d) + " leaves the flight volume of '" +
                             preset.name + "' at t = " + Metres(tm) + " s"};
        }
        break;
      }
    }
  }
  if (first_outside) {
    first_outside->message += " (" + std::to_string(outside) + " drones leave it)";
    result.diagnostics.push_back(*first_outside);
  }

  result.plan.metres_per_pixel = formation.metres_per_pixel;
  Eigen::Matrix3d m = Eigen::Matrix3d::Zero();
  m.block<3, 2>(0, 0) = formation.linear;
  m.col(2) = formation.offset;
  result.plan.image_to_world = m;
  result.plan.required_extra_drones = allocation.drone_deficit;
  if (auto valid = result.plan.Validate(); !valid) {
    return tl::unexpected<Error>(
        valid.error().WithContext("planner produced an invalid show (bug)"));
  }
  progress.Report(1.0, "planned");
  return result;
}

Expected<PlanResult> PlanShow(const TrackSet& tracks, int drone_count, const PlanParams& params,
                              const Progress& progress, int* drones_that_fit) {
  auto preset = FindVehiclePreset(params.vehicle_preset);
  if (!preset) return tl::unexpected<Error>(preset.error());
  auto formation =
      PreprocessTracks(tracks, *preset, params, progress.Sub(0.0, 0.3), drones_that_fit);
  if (!formation) return tl::unexpected<Error>(formation.error());
  auto allocation = AllocateFormation(*formation, drone_count, *preset, params);
  if (!allocation) return tl::unexpected<Error>(allocation.error());
  const int fleet = drone_count + allocation->drone_deficit;
  auto result =
      AssembleShow(*formation, *allocation, fleet, *preset, params, progress.Sub(0.4, 1.0));
  if (!result) return result;
  if (params.max_show_duration_s > 0.0 &&
      result->summary.show_duration_s > params.max_show_duration_s) {
    const PlanSummary& sum = result->summary;
    return MakeError(
        ErrorCode::kInfeasible,
        "the shortest show these limits allow is " + Metres(sum.show_duration_s) +
            " s (formation " + Metres(sum.formation_duration_s) + " s, its tempo set by " +
            sum.tempo_set_by + " at t = " + Metres(sum.tempo_slowest_show_s) +
            " s), longer than plan.max_show_duration_s = " + Metres(params.max_show_duration_s) +
            " s; raise it, shrink the formation (plan.target_spacing_m) or track fewer points");
  }
  if (allocation->drone_deficit > 0) {
    result->diagnostics.insert(
        result->diagnostics.begin(),
        Diagnostic{Severity::kWarning, "plan.drone-deficit", std::nullopt, std::nullopt,
                   "the formation needs " + std::to_string(allocation->drone_deficit) +
                       " drones more than the fleet of " + std::to_string(drone_count) +
                       " (K_miss); the plan uses " + std::to_string(fleet) +
                       " drones. Re-run tracking with " +
                       std::to_string(allocation->drone_deficit) + " fewer points, or add drones"});
  }
  return result;
}

}  // namespace swan::plan
