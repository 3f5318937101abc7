// The show planner (DESIGN.md §1, stage `plan`; the paper's "Show Planning" section): turns the
// tracker's image-space segments into one C^2 reference trajectory per drone, from takeoff to
// landing, with phases and an LED track.
//
// Three steps, each a function so callers (the bench) can time them; PlanShow runs all three.
//  1. PreprocessTracks: drop segments shorter than min_segment_frames; fit each with a GCV cubic
//     smoothing spline (smoothing_spline.h); scale space so the nn_percentile-th percentile of
//     nearest-neighbour distances among simultaneously active points (KD-tree, nanoflann, on a
//     grid of nn_samples_per_frame samples per frame) equals segment_spacing_factor x the preset's
//     base distance; scale time so peak speed and acceleration stay below segment_*_factor x the
//     preset's limits; project onto the show plane (DESIGN.md §5). Fails (kInfeasible) when the
//     formation at that spacing does not fit the preset's flight volume, saying how many drones
//     would fit.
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
// formation needs) stay on their pads for the whole show.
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
#include "core/plan/smoothing_spline.h"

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

  // Preprocessing (reference §1.6 defaults).
  int min_segment_frames = 5;
  double nn_percentile = 0.5;           // percent: the 0.5th percentile, not the median
  double segment_spacing_factor = 2.5;  // x base distance = 0.375 m for a Crazyflie
  int nn_samples_per_frame = 2;
  double segment_speed_factor = 0.4;
  double segment_accel_factor = 0.4;

  // Allocation.
  double align_weight = 1.0;
  int transition_candidates = 24;  // k nearest feasible transition arcs per segment end; 0: all
  double transition_speed_factor = 1.0;
  double transition_accel_factor = 1.0;

  // Assembly.
  double takeoff_speed_factor = 0.75;
  double takeoff_accel_factor = 0.75;
  double final_speed_factor = 0.7;
  double final_accel_factor = 0.7;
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

  // Stage only: plan with the extra drones when the fleet is short, instead of failing.
  bool allow_extra_drones = false;
  // Stage only: per-drone CSV sample rate (0: no CSV).
  double csv_rate_hz = 2.0;

  [[nodiscard]] Expected<void> Validate() const;
};

const ParamTable<PlanParams>& PlanParamTable();

// One kept segment after preprocessing.
struct FormationSegment {
  int track_index = -1;  // into TrackSet::segments
  int start_frame = 0;
  int frame_count = 0;
  SmoothingSpline spline;  // pixels over video frames
  std::vector<Rgb> colours;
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
  double frame_duration_s = 0.0;  // formation seconds per video frame
  int first_frame = 0;
  double duration_s = 0.0;  // formation time of the last frame
  int peak_active = 0;
  double nn_percentile_px = 0.0;
  int dropped_segments = 0;
  Eigen::Vector3d depth_axis = Eigen::Vector3d::UnitY();

  // The world state of segment `i` at formation time t (clamped to the segment).
  [[nodiscard]] State3 StateAt(int i, double t_s) const;
  [[nodiscard]] std::vector<SegmentEnds> Ends() const;
};

// kInfeasible when the formation does not fit the preset's flight volume at the segment spacing;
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
  double formation_duration_s = 0.0;
  double time_stretch = 1.0;
  double metres_per_pixel = 0.0;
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
  // summary.time_stretch * t.
  double formation_start_s = 0.0;
};

// Builds the show for `fleet_drones` drones (>= drones needed by `allocation`).
Expected<PlanResult> AssembleShow(const Formation& formation, const Allocation& allocation,
                                  int fleet_drones, const VehiclePreset& preset,
                                  const PlanParams& params, const Progress& progress = {});

// All three steps for a fleet of `drone_count`. When the fleet is short (K_miss > 0) the plan is
// built for drone_count + K_miss drones, summary.drone_deficit says so and a warning
// "plan.drone-deficit" is added; callers that cannot add drones should re-run tracking with a
// point budget of NextTrackerPointBudget(...) (the paper's loop) or fail.
// `drones_that_fit`: as for PreprocessTracks.
Expected<PlanResult> PlanShow(const TrackSet& tracks, int drone_count, const PlanParams& params,
                              const Progress& progress = {}, int* drones_that_fit = nullptr);

// The paper's retry rule: re-run the tracker with K_hat_max - K_miss points (at least 1).
[[nodiscard]] int NextTrackerPointBudget(int current_budget, int drone_deficit);

}  // namespace swan::plan
