// The show planner (DESIGN.md §1, stage `plan`; the paper's "Show Planning" section): turns the
// tracker's image-space segments into one C^2 reference trajectory per drone, from takeoff to
// landing, with phases and an LED track.
//
// Three steps, each a function so callers (the bench) can time them; PlanShow runs all three.
//  1. PreprocessTracks: drop segments shorter than min_segment_frames; fit each with a GCV cubic
//     smoothing spline (smoothing_spline.h); scale space so the *median* nearest-neighbour
//     distance among simultaneously active points (KD-tree, nanoflann, on a grid of
//     nn_samples_per_frame samples per frame) equals the target spacing (target_spacing_m, or
//     the preset's formation_spacing_m), smaller only where the flight volume needs it; cut
//     segments at tracking glitches (formation_cleanup.h: a jump the point's neighbours do not
//     make); push apart the pairs closer than close_pair_fraction x the spacing, in the
//     envelope's metric; project onto the show plane (DESIGN.md §5); and time the formation with
//     a monotone C^2 warp (time_warp.h) that plays the clip slower only where the motion needs
//     it, within segment_*_factor x the preset's limits. Fails (kInfeasible) when the formation
//     does not fit the preset's flight volume even at the envelope's spacing, saying how many
//     drones would fit, and when the warp needs more slowdown than max_slowdown.
//  2. AllocateFormation: min-cost flow allocation (allocation.h, eq. 9-14), with K_miss.
//  3. AssembleShow: pads on a ground grid (behind the formation for a vertical plane, under it for
//     a horizontal one), one pad per drone by the Hungarian algorithm (cost: urgency-weighted
//     ground distance to the first and last formation point); takeoffs (vertical rest-to-rest
//     ascent, then a quintic into the first segment's state), transitions (quintic BVPs, shortest
//     first, depth bumps on conflict) and landings (the mirror image), each checked against the
//     committed trajectories (conflict_index.h); a conflicting takeoff or landing is staggered
//     (a slower approach, and on alternate tries a higher approach layer); any conflict left is a
//     Diagnostic "plan.residual-conflict" with both drones and the time. Neighbours that already
//     conflict with the drone where a manoeuvre joins the formation (formation spacing inside the
//     planning envelope) are left to the safety filter and counted in formation_conflicts_ignored.
//     Ground pads are not checked: they are spaced beyond the envelope. Finally one uniform time
//     stretch brings every trajectory within final_*_factor x the preset's limits.
//
// Show time 0 is when the first drone leaves its pad; every drone's path covers [0, duration_s]
// (on its pad outside its flight), degree 5, C^2 everywhere. Spare drones (fleet larger than the
// formation needs) stay on their pads for the whole show. The plan stores the formation's time
// map (ShowPlan::time_map: which video frame the formation depicts at each show time).
#pragma once

#include <Eigen/Core>
#include <string>
#include <vector>

#include "core/common/diagnostic.h"
#include "core/common/error.h"
#include "core/common/params.h"
#include "core/common/progress.h"
#include "core/model/show_plan.h"
#include "core/model/track_set.h"
#include "core/model/vehicle_preset.h"
#include "core/plan/allocation.h"
#include "core/plan/led_colour.h"
#include "core/plan/smoothing_spline.h"
#include "core/plan/time_warp.h"

namespace swan::plan {

enum class PlaneChoice { kPreset, kVertical, kHorizontal };

struct PlanParams {
  // Name of the vehicle preset (core/model/vehicle_preset.h) the show is planned for.
  std::string vehicle_preset = "crazyflie-sim";
  // The show plane; kPreset takes the preset's default.
  PlaneChoice show_plane = PlaneChoice::kPreset;
  // Vertical plane: altitude of the image bottom; horizontal: altitude of the plane. Negative:
  // the preset's (bottom_altitude_m, or plane_offset_m for its own horizontal plane).
  double altitude_m = -1.0;

  // Preprocessing. The reference scaled its 0.5th-percentile spacing to 2.5 x the base
  // distance (plan.nn_percentile, plan.segment_spacing_factor, retired): a formation 2.5-3 x
  // sparser than it needs, whose few close pairs set the scale. Now the median spacing meets
  // the target and the close pairs are separated.
  int min_segment_frames = 5;
  // The formation's median nearest-neighbour distance (m); negative: the preset's
  // formation_spacing_m. At least 1 / close_pair_fraction x the envelope's horizontal semi-axis.
  double target_spacing_m = -1.0;
  // Pairs closer than this x the target spacing (in the envelope's metric) are pushed apart.
  double close_pair_fraction = 2.0 / 3.0;
  int nn_samples_per_frame = 2;
  // Below the transition and takeoff factors: those manoeuvres must reach a segment's state.
  double segment_speed_factor = 0.7;
  double segment_accel_factor = 0.6;
  // Tempo (the time warp): the largest |d ln(rate) / dt| (1/s), the slowest playback relative to
  // the clip the artist accepts (0: any) and the longest show (0: any).
  double tempo_change_per_s = 0.25;
  double max_slowdown = 0.0;
  double max_show_duration_s = 0.0;
  // Glitches: a one-frame step off its neighbours' median by more than glitch_spacing_factor x
  // the median spacing and glitch_spread_factor x their own spread cuts the segment.
  double glitch_spacing_factor = 1.0;
  double glitch_spread_factor = 4.0;

  // Allocation.
  double align_weight = 1.0;
  int transition_candidates = 24;  // k nearest feasible transition arcs per segment end; 0: all
  double transition_speed_factor = 0.8;
  double transition_accel_factor = 1.0;

  // Assembly.
  double takeoff_speed_factor = 0.8;
  double takeoff_accel_factor = 0.8;
  // The safety filter keeps the rest of the preset's limits for its corrections.
  double final_speed_factor = 0.8;
  double final_accel_factor = 0.8;
  // The envelope used for the planner's conflict checks, as a multiple of the preset's. Below 1
  // because the formation itself is spaced at 2.5 x the base distance, which can be inside the
  // full (downwash-stretched) envelope; the safety stage enforces the full one.
  double conflict_envelope_scale = 0.8;
  double conflict_sample_s = 0.05;
  double bump_step_m = 0.05;
  int bump_max_tries = 40;
  double stagger_step_s = 0.5;
  int stagger_max_steps = 8;
  // Vertical plane: distance from the formation plane to the nearest pad row (behind it, +y).
  double pad_margin_m = 1.0;

  // LEDs.
  int led_smoothing_frames = 2;  // moving-average half width over the tracked colours
  double led_dim = 0.0;          // brightness fraction outside active phases (0: off)
  LedColourMode led_colours = LedColourMode::kTracked;
  double led_min_brightness = 0.5;  // kTracked: the floor of the largest channel, x 255

  // Stage only: plan with the extra drones when the fleet is short, instead of failing.
  bool allow_extra_drones = false;
  // Stage only: per-drone CSV sample rate (0: no CSV).
  double csv_rate_hz = 2.0;

  [[nodiscard]] Expected<void> Validate() const;
  // The target spacing for `preset`: target_spacing_m, or the preset's when negative.
  [[nodiscard]] double TargetSpacing(const VehiclePreset& preset) const;
};

const ParamTable<PlanParams>& PlanParamTable();

// One kept segment after preprocessing.
struct GlitchSummary {
  int glitches = 0;  // one-frame jumps cut
  int segments_cut = 0;
  int pieces_dropped = 0;  // pieces left shorter than min_segment_frames
};

struct SeparationSummary {
  int point_frames_moved = 0;
  double max_move_m = 0.0;
  int close_pairs_before = 0;  // point pairs per frame inside the separation ellipse
  int close_pairs_after = 0;
};

struct FormationSegment {
  int track_index = -1;  // into TrackSet::segments
  int start_frame = 0;
  int frame_count = 0;
  SmoothingSpline spline;  // pixels over video frames
  std::vector<Rgb> colours;  // the LED colour per frame (led_colour.h of the tracked colour)
  double start_s = 0.0;  // formation time of the first frame
  double end_s = 0.0;    // formation time of the last frame
};

struct Formation {
  std::vector<FormationSegment> segments;
  ShowPlane plane = ShowPlane::kVertical;
  // world = linear * pixel + offset (metres).
  Eigen::Matrix<double, 3, 2> linear = Eigen::Matrix<double, 3, 2>::Zero();
  Eigen::Vector3d offset = Eigen::Vector3d::Zero();
  double metres_per_pixel = 0.0;
  // Formation time <-> video frame; formation time 0 is the first frame.
  TimeWarp warp;
  double frame_duration_s = 0.0;  // mean formation seconds per video frame
  double fps = 0.0;               // of the tracked video
  int first_frame = 0;
  double duration_s = 0.0;  // formation time of the last frame
  int peak_active = 0;
  double median_spacing_px = 0.0;
  double target_spacing_m = 0.0;
  bool scale_set_by_volume = false;  // the flight volume, not the target spacing, set the scale
  // How many times the formation's points would fit in the flight volume at the least spacing
  // the envelope allows ((s_max / s_least)^2; at least 1 for a planned formation).
  double volume_capacity = 0.0;
  int dropped_segments = 0;
  GlitchSummary glitches;
  SeparationSummary separation;
  TempoConstraint tempo_binding = TempoConstraint::kClipPace;
  double slowest_frame = 0.0;     // where the warp plays slowest
  double slowest_rate_fps = 0.0;  // and how fast there
  // The shortest formation duration at which a uniform time scale meets the preset's full speed
  // and acceleration limits at this scale (issue 27's tempo bound).
  double tempo_bound_s = 0.0;
  Eigen::Vector3d depth_axis = Eigen::Vector3d::UnitY();

  // The formation time of video frame `frame`.
  [[nodiscard]] double TimeOfFrame(double frame) const { return warp.TimeAtFrame(frame); }
  // The world state of segment `i` at formation time t (clamped to the segment).
  [[nodiscard]] State3 StateAt(int i, double t_s) const;
  [[nodiscard]] std::vector<SegmentEnds> Ends() const;
};

// kInfeasible when the formation does not fit the preset's flight volume even at the least spacing
// the envelope allows (envelope_xy / close_pair_fraction);
// then, where `drones_that_fit` is given, it receives about how many active points would fit at
// the formation's peak (what the tracker could be asked for instead).
Expected<Formation> PreprocessTracks(const TrackSet& tracks, const VehiclePreset& preset,
                                     const PlanParams& params, const Progress& progress = {},
                                     int* drones_that_fit = nullptr);

Expected<Allocation> AllocateFormation(const Formation& formation, int drone_count,
                                       const VehiclePreset& preset, const PlanParams& params);

struct PlanSummary {
  int fleet_drones = 0;   // drones in the plan (the project's count, plus K_miss if allowed)
  int drones_used = 0;    // drones that fly
  int drone_deficit = 0;  // K_miss
  int segments_in = 0;
  int segments_kept = 0;
  int transitions = 0;
  int bumped_transitions = 0;
  int staggered_takeoffs = 0;
  int staggered_landings = 0;
  int residual_conflicts = 0;
  // Neighbours already in conflict with a manoeuvre's drone where it joins or leaves the formation
  // (formation spacing inside the planning envelope), excluded from that manoeuvre's check.
  int formation_conflicts_ignored = 0;
  double show_duration_s = 0.0;
  double formation_duration_s = 0.0;  // after the final stretch
  double clip_duration_s = 0.0;       // of the formation's frames in the source video
  double time_stretch = 1.0;
  double metres_per_pixel = 0.0;
  double target_spacing_m = 0.0;
  double median_spacing_m = 0.0;  // of the formation as planned (before separation)
  std::string scale_set_by;       // "spacing" or "flight volume"
  double volume_capacity = 0.0;   // Formation::volume_capacity
  GlitchSummary glitches;
  SeparationSummary separation;
  // What set the tempo where it is slowest, the show time there and the slowdown relative to the
  // clip; the tempo bound (Formation::tempo_bound_s, after the final stretch: unchanged) and the
  // ratio formation_duration_s / tempo_bound_s.
  std::string tempo_set_by;
  double tempo_slowest_show_s = 0.0;
  double tempo_slowest_slowdown = 0.0;
  double tempo_bound_s = 0.0;
  double tempo_ratio = 0.0;
  double peak_speed_mps = 0.0;
  double peak_accel_mps2 = 0.0;
};

struct PlanResult {
  ShowPlan plan;
  PlanSummary summary;
  Diagnostics diagnostics;
  // For each Formation segment, the drone that flies it.
  std::vector<int> segment_drone;
  // Show time of formation time 0; formation time t is show time formation_start_s +
  // summary.time_stretch * t (the plan's time_map holds the same map per video frame).
  double formation_start_s = 0.0;
};

// Builds the show for `fleet_drones` drones (>= drones needed by `allocation`).
Expected<PlanResult> AssembleShow(const Formation& formation, const Allocation& allocation,
                                  int fleet_drones, const VehiclePreset& preset,
                                  const PlanParams& params, const Progress& progress = {});

// All three steps for a fleet of `drone_count`. When the fleet is short (K_miss > 0) the plan is
// built for drone_count + K_miss drones, summary.drone_deficit says so and a warning
// "plan.drone-deficit" is added; callers that cannot add drones should re-run tracking with a
// point budget of NextTrackerPointBudget(...) (the fleet loop) or fail.
// `drones_that_fit`: as for PreprocessTracks.
Expected<PlanResult> PlanShow(const TrackSet& tracks, int drone_count, const PlanParams& params,
                              const Progress& progress = {}, int* drones_that_fit = nullptr);

// The fleet loop's next tracker point budget (the paper's loop, in both directions). The drones a
// formation needs grow about in proportion to the points tracked (eq. 4 scales the point count
// with the mask area up to K_max), so the budget is scaled by the fleet's share of what the plan
// used: `drones_needed` > `fleet` (a deficit) gives a smaller budget aimed at kFleetFillTarget of
// the fleet, at least one point fewer and at least 1 (the paper's K_hat_max - K_miss undershoots:
// a 500-drone whale fell to 427 flying drones); `drones_needed` < kFleetFillMin x `fleet` (spare
// drones at the busiest moment) gives a larger one aimed at kFleetFillTarget. Otherwise the budget
// is kept (the return value equals current_budget).
inline constexpr double kFleetFillTarget = 0.975;
inline constexpr double kFleetFillMin = 0.95;
[[nodiscard]] int NextTrackerPointBudget(int current_budget, int fleet, int drones_needed);

}  // namespace swan::plan
