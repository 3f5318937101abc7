// `swan bench plan`: times the planner's sub-steps (preprocessing, min-cost-flow allocation,
// assembly) on a named studio clip's tracks (the real pipeline up to the plan, cached in a
// project folder), a saved TrackSet or a synthetic formation, and prints what the plan looks like.
#include <tbb/global_control.h>

#include <chrono>
#include <cstdio>
#include <iostream>
#include <memory>
#include <nlohmann/json.hpp>
#include <string>

#include "app/cli/clip_project.h"
#include "app/cli/command_set.h"
#include "core/model/track_set.h"
#include "core/plan/show_planner.h"
#include "core/plan/synthetic_tracks.h"

namespace swan::cli {
namespace {

struct BenchPlanOptions {
  int drones = 2000;
  int points = 0;  // synthetic slots; 0: the drone count
  int frames = 81;
  std::string tracks_dir;
  std::string clip;         // a named studio clip: its tracks from the pipeline
  std::string project_dir;  // with clip; empty: out/bench/<clip>-<N>d
  std::string preset = "crazyflie-sim";
  std::uint64_t seed = 1;
};

int BenchPlan(const GlobalOptions& global, const pipeline::StageRegistry& registry,
              const BenchPlanOptions& options) {
  using Clock = std::chrono::steady_clock;
  auto seconds = [](Clock::time_point a, Clock::time_point b) {
    return std::chrono::duration<double>(b - a).count();
  };
  TrackSet tracks;
  std::string source;
  plan::PlanParams params;
  int drones = options.drones;
  nlohmann::json upstream_s = nlohmann::json::object();
  std::string upstream_text;
  nlohmann::json tracker_max_points;  // the clip project's track.max_points (retries lower it)
  if (!options.clip.empty() && !options.tracks_dir.empty()) {
    return ReportError(global,
                       Error{ErrorCode::kInvalidArgument, "give --clip or --tracks, not both"});
  }
  if (!options.clip.empty()) {
    // The real pipeline up to the plan (its retries decide how many points are tracked), then
    // the planner again on the final tracks with the project's plan parameters, timed.
    auto run = RunBenchClipProject(registry, "plan", options.clip, options.drones,
                                   options.project_dir, "plan", global.quiet);
    if (!run) return ReportError(global, run.error());
    auto track = run->Report("track");
    if (!track) return ReportError(global, track.error());
    upstream_s = run->StageSecondsJson();
    upstream_text = run->StageSecondsText();
    auto loaded = LoadTrackSet(track->dir);
    if (!loaded) return ReportError(global, loaded.error());
    tracks = std::move(*loaded);
    auto project_params = plan::PlanParamTable().FromJson(run->project.Stage("plan").params);
    if (!project_params) return ReportError(global, project_params.error());
    params = *project_params;
    drones = run->project.Settings().drones;
    tracker_max_points = run->project.Stage("track").params.value("max_points", nlohmann::json());
    source = "clip " + options.clip + " (" + track->dir.string() + ")";
  } else if (!options.tracks_dir.empty()) {
    auto loaded = LoadTrackSet(options.tracks_dir);
    if (!loaded) return ReportError(global, loaded.error());
    tracks = std::move(*loaded);
    source = options.tracks_dir;
  } else {
    plan::SyntheticTracksOptions o;
    o.points = options.points > 0 ? options.points : options.drones;
    o.frames = options.frames;
    o.seed = options.seed;
    tracks = plan::MakeSyntheticTracks(o);
    source = "synthetic sunflower disk, " + std::to_string(o.points) + " slots, " +
             std::to_string(o.frames) + " frames";
  }
  if (options.clip.empty()) params.vehicle_preset = options.preset;
  auto preset = FindVehiclePreset(params.vehicle_preset);
  if (!preset) return ReportError(global, preset.error());

  const auto t0 = Clock::now();
  auto formation = plan::PreprocessTracks(tracks, *preset, params);
  if (!formation) return ReportError(global, formation.error());
  const auto t1 = Clock::now();
  auto allocation = plan::AllocateFormation(*formation, drones, *preset, params);
  if (!allocation) return ReportError(global, allocation.error());
  const auto t2 = Clock::now();
  auto result = plan::AssembleShow(*formation, *allocation, drones + allocation->drone_deficit,
                                   *preset, params);
  if (!result) return ReportError(global, result.error());
  const auto t3 = Clock::now();
  const auto& s = result->summary;
  // Warnings of the plan by code (residual conflicts, geofence), as the stage reports them.
  nlohmann::json warnings = nlohmann::json::object();
  for (const Diagnostic& d : result->diagnostics) {
    if (d.severity != Severity::kWarning) continue;
    warnings[d.code] = warnings.value(d.code, 0) + 1;
  }
  const int threads = static_cast<int>(
      tbb::global_control::active_value(tbb::global_control::max_allowed_parallelism));

  if (global.json) {
    std::cout << nlohmann::json{{"benchmark", "plan"},
                                {"source", source},
                                {"drones", drones},
                                {"tracker_max_points", tracker_max_points},
                                {"pipeline_stage_s", upstream_s},
                                {"segments_in", s.segments_in},
                                {"segments_kept", s.segments_kept},
                                {"peak_active", formation->peak_active},
                                {"preprocess_s", seconds(t0, t1)},
                                {"allocate_s", seconds(t1, t2)},
                                {"assemble_s", seconds(t2, t3)},
                                {"total_s", seconds(t0, t3)},
                                {"drones_used", s.drones_used},
                                {"drone_deficit", s.drone_deficit},
                                {"transition_arcs", allocation->transition_arcs},
                                {"transitions", s.transitions},
                                {"bumped_transitions", s.bumped_transitions},
                                {"staggered_takeoffs", s.staggered_takeoffs},
                                {"staggered_landings", s.staggered_landings},
                                {"residual_conflicts", s.residual_conflicts},
                                {"formation_conflicts_ignored", s.formation_conflicts_ignored},
                                {"show_duration_s", s.show_duration_s},
                                {"formation_duration_s", s.formation_duration_s},
                                {"clip_duration_s", s.clip_duration_s},
                                {"time_stretch", s.time_stretch},
                                {"metres_per_pixel", s.metres_per_pixel},
                                {"median_spacing_m", s.median_spacing_m},
                                {"scale_set_by", s.scale_set_by},
                                {"glitches_cut", s.glitches.glitches},
                                {"close_pairs_before", s.separation.close_pairs_before},
                                {"close_pairs_after", s.separation.close_pairs_after},
                                {"tempo_set_by", s.tempo_set_by},
                                {"tempo_slowest_show_s", s.tempo_slowest_show_s},
                                {"tempo_slowest_slowdown", s.tempo_slowest_slowdown},
                                {"tempo_bound_s", s.tempo_bound_s},
                                {"tempo_ratio", s.tempo_ratio},
                                {"warnings", warnings},
                                {"cpu_threads", threads}}
                     .dump(2)
              << "\n";
    return 0;
  }
  std::printf(
      "plan: %d drones, %s (%d segments, %d kept, peak %d active), preset %s, %d CPU "
      "threads\n",
      drones, source.c_str(), s.segments_in, s.segments_kept, formation->peak_active,
      preset->name.c_str(), threads);
  if (!upstream_text.empty()) {
    std::printf("  pipeline (cached after the first run): %s; track.max_points %s\n",
                upstream_text.c_str(), tracker_max_points.dump().c_str());
  }
  std::printf("  preprocess (GCV splines, KD-tree scale, time scale): %8.3f s\n", seconds(t0, t1));
  std::printf("  allocate (min-cost flow, %zu transition arcs):        %8.3f s\n",
              allocation->transition_arcs, seconds(t1, t2));
  std::printf("  assemble (pads, transitions, takeoff/landing, time):  %8.3f s\n", seconds(t2, t3));
  std::printf("  total:                                                %8.3f s\n", seconds(t0, t3));
  std::printf(
      "  drones used %d of %d (K_miss %d), transitions %d (%d bumped), staggered "
      "takeoffs %d, landings %d, residual conflicts %d\n",
      s.drones_used, s.fleet_drones, s.drone_deficit, s.transitions, s.bumped_transitions,
      s.staggered_takeoffs, s.staggered_landings, s.residual_conflicts);
  for (const auto& [code, count] : warnings.items()) {
    std::printf("  warning %s: %d\n", code.c_str(), count.get<int>());
  }
  std::printf(
      "  show duration %.1f s (formation %.1f s for a %.1f s clip, after the x%.3f final "
      "stretch), %.4f m/px, median spacing %.3f m (scale set by %s)\n",
      s.show_duration_s, s.formation_duration_s, s.clip_duration_s, s.time_stretch,
      s.metres_per_pixel, s.median_spacing_m, s.scale_set_by.c_str());
  std::printf(
      "  tempo set by %s at t = %.1f s (%.1f x slower than the clip); tempo bound %.1f s, "
      "ratio %.2f; %d glitches cut; close pairs %d -> %d\n",
      s.tempo_set_by.c_str(), s.tempo_slowest_show_s, s.tempo_slowest_slowdown, s.tempo_bound_s,
      s.tempo_ratio, s.glitches.glitches, s.separation.close_pairs_before,
      s.separation.close_pairs_after);
  return 0;
}

}  // namespace

void AddPlanCommands(CommandSet& set) {
  auto options = std::make_shared<BenchPlanOptions>();
  CLI::App* cmd = set.bench->add_subcommand(
      "plan", "Time the show planner (smoothing, scaling, min-cost flow, assembly)");
  set.add_global_flags(cmd);
  cmd->add_option("--drones", options->drones, "Fleet size")
      ->capture_default_str()
      ->check(CLI::Range(1, 100000));
  cmd->add_option("--clip", options->clip,
                  "A named studio clip (swan studio list): plan its tracks from the real pipeline");
  cmd->add_option("--project", options->project_dir,
                  "With --clip: the project folder (default out/bench/<clip>-<N>d; upstream "
                  "stages are cached there)");
  cmd->add_option("--tracks", options->tracks_dir,
                  "A saved TrackSet folder (tracks.json + arrays); default: synthetic tracks");
  cmd->add_option("--points", options->points, "Synthetic slots (0: the drone count)")
      ->check(CLI::Range(0, 100000));
  cmd->add_option("--frames", options->frames, "Synthetic frames")
      ->capture_default_str()
      ->check(CLI::Range(6, 10000));
  cmd->add_option("--preset", options->preset, "Vehicle preset (not with --clip: the project's)")
      ->capture_default_str();
  cmd->add_option("--seed", options->seed, "Synthetic seed")->capture_default_str();
  GlobalOptions* global = set.global;
  const pipeline::StageRegistry* registry = set.registry;
  set.Handle(cmd, [options, global, registry] { return BenchPlan(*global, *registry, *options); });
}

}  // namespace swan::cli
