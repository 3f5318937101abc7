#include "core/plan/plan_stage.h"

#include <algorithm>
#include <cstdio>
#include <nlohmann/json.hpp>
#include <string>

#include "core/common/atomic_file.h"
#include "core/model/show_plan.h"
#include "core/model/track_set.h"
#include "core/plan/show_planner.h"

namespace swan::plan {
namespace {

constexpr const char* kSummaryFile = "plan_summary.json";

// The tracker's K_hat_max for the tracks in `track_dir` (track_metrics.json's tracker.max_points),
// or `fallback` (the project's drone count, the tracker's default) when it is not recorded.
int TrackerPointBudget(const std::filesystem::path& track_dir, int fallback) {
  auto text = ReadFileToString(track_dir / "track_metrics.json");
  if (!text) return fallback;
  const auto j = nlohmann::json::parse(*text, nullptr, /*allow_exceptions=*/false);
  if (!j.is_object() || !j.contains("tracker") || !j["tracker"].is_object()) return fallback;
  const auto& budget = j["tracker"].value("max_points", nlohmann::json());
  return budget.is_number_integer() && budget.get<int>() > 0 ? budget.get<int>() : fallback;
}

nlohmann::json SummaryJson(const PlanSummary& s, const Diagnostics& diagnostics) {
  nlohmann::json j;
  j["fleet_drones"] = s.fleet_drones;
  j["drones_used"] = s.drones_used;
  j["drone_deficit"] = s.drone_deficit;
  j["segments_in"] = s.segments_in;
  j["segments_kept"] = s.segments_kept;
  j["transitions"] = s.transitions;
  j["bumped_transitions"] = s.bumped_transitions;
  j["staggered_takeoffs"] = s.staggered_takeoffs;
  j["staggered_landings"] = s.staggered_landings;
  j["residual_conflicts"] = s.residual_conflicts;
  j["formation_conflicts_ignored"] = s.formation_conflicts_ignored;
  j["show_duration_s"] = s.show_duration_s;
  j["formation_duration_s"] = s.formation_duration_s;
  j["clip_duration_s"] = s.clip_duration_s;
  j["time_stretch"] = s.time_stretch;
  j["metres_per_pixel"] = s.metres_per_pixel;
  j["target_spacing_m"] = s.target_spacing_m;
  j["median_spacing_m"] = s.median_spacing_m;
  j["scale_set_by"] = s.scale_set_by;
  j["volume_capacity"] = s.volume_capacity;
  j["glitches"] = {{"cut", s.glitches.glitches},
                   {"segments_cut", s.glitches.segments_cut},
                   {"pieces_dropped", s.glitches.pieces_dropped}};
  j["separation"] = {{"point_frames_moved", s.separation.point_frames_moved},
                     {"max_move_m", s.separation.max_move_m},
                     {"close_pairs_before", s.separation.close_pairs_before},
                     {"close_pairs_after", s.separation.close_pairs_after}};
  j["tempo"] = {{"set_by", s.tempo_set_by},
                {"slowest_show_s", s.tempo_slowest_show_s},
                {"slowest_slowdown", s.tempo_slowest_slowdown},
                {"bound_s", s.tempo_bound_s},
                {"ratio", s.tempo_ratio}};
  j["peak_speed_mps"] = s.peak_speed_mps;
  j["peak_accel_mps2"] = s.peak_accel_mps2;
  j["diagnostics"] = diagnostics;
  return j;
}

// "formation 95.3 s for a 5.0 s clip, tempo set by speed at t = 40.1 s (12.0 x slower than
// the clip), 1.31 x the tempo bound".
std::string TempoLine(const PlanSummary& s) {
  char buf[256];
  std::snprintf(buf, sizeof buf,
                "formation %.1f s for a %.1f s clip, tempo set by %s at t = %.1f s (%.1f x slower "
                "than the clip), %.2f x the tempo bound; scale set by %s",
                s.formation_duration_s, s.clip_duration_s, s.tempo_set_by.c_str(),
                s.tempo_slowest_show_s, s.tempo_slowest_slowdown, s.tempo_ratio,
                s.scale_set_by.c_str());
  return buf;
}

// Drones airborne (z > kAirborneZ) at the busiest 1 Hz sample of the show: issue 27's "fleet at
// peak", here on the plan.
int PeakAirborne(const Show& show) {
  constexpr double kAirborneZ = 0.3;
  int best = 0;
  for (double t = 0.0; t <= show.duration_s; t += 1.0) {
    int up = 0;
    for (const auto& d : show.drones) up += d.path.Evaluate(t).z() > kAirborneZ ? 1 : 0;
    best = std::max(best, up);
  }
  return best;
}

// csv/drone_NNNN.csv: t_s, x_m, y_m, z_m, vx_mps, vy_mps, vz_mps, r, g, b, phase.
Expected<void> WriteCsv(const Show& show, double rate_hz, const std::filesystem::path& dir) {
  const std::filesystem::path csv_dir = dir / "csv";
  std::error_code ec;
  std::filesystem::create_directories(csv_dir, ec);
  if (ec)
    return MakeError(ErrorCode::kIo, "cannot create " + csv_dir.string() + ": " + ec.message());
  const int samples = static_cast<int>(std::floor(show.duration_s * rate_hz)) + 1;
  for (int d = 0; d < show.DroneCount(); ++d) {
    const DroneTrack& track = show.drones[static_cast<std::size_t>(d)];
    std::string text = "t_s,x_m,y_m,z_m,vx_mps,vy_mps,vz_mps,r,g,b,phase\n";
    char line[256];
    for (int k = 0; k < samples; ++k) {
      const double t = std::min(show.duration_s, k / rate_hz);
      const Eigen::Vector3d p = track.path.Evaluate(t);
      const Eigen::Vector3d v = track.path.Evaluate(t, 1);
      const Rgb c = track.leds.ColourAt(t);
      std::snprintf(line, sizeof line, "%.4f,%.5f,%.5f,%.5f,%.5f,%.5f,%.5f,%d,%d,%d,%s\n", t, p.x(),
                    p.y(), p.z(), v.x(), v.y(), v.z(), c[0], c[1], c[2],
                    std::string(FlightPhaseName(track.PhaseAt(t))).c_str());
      text += line;
    }
    char name[32];
    std::snprintf(name, sizeof name, "drone_%04d.csv", d);
    // The stage's output folder is committed atomically as a whole (artifact_store.h).
    if (auto w = WriteStagedFile(csv_dir / name, text); !w) return w;
  }
  return {};
}

}  // namespace

pipeline::StageDefinition PlanStageDefinition() {
  pipeline::StageDefinition stage;
  stage.name = "plan";
  stage.title = "Show planning";
  stage.doc =
      "Scales, allocates (min-cost flow) and assembles C2 drone trajectories with takeoff and "
      "landing";
  stage.inputs = {"track"};
  stage.params = PlanParamTable().Schema();

  pipeline::StageBackend backend;
  backend.name = "flow";
  // 2: median-spacing scale, close-pair separation, glitch cuts, the time warp and time map.
  backend.version = 2;
  backend.doc =
      "GCV smoothing, median-spacing scaling, a C2 time warp, min-cost-flow allocation, C2 "
      "assembly (default)";
  backend.run = [](const pipeline::StageContext& ctx) -> Expected<pipeline::StageOutcome> {
    auto params = PlanParamTable().FromJson(ctx.params);
    if (!params) return tl::unexpected<Error>(params.error());
    auto tracks = LoadTrackSet(ctx.Input("track").dir, ctx.progress.Sub(0.0, 0.05));
    if (!tracks) return tl::unexpected<Error>(tracks.error());
    int drones_that_fit = -1;
    auto planned = PlanShow(*tracks, ctx.project.drones, *params, ctx.progress.Sub(0.05, 0.9),
                            &drones_that_fit);
    if (!planned && drones_that_fit >= 0) {
      // The formation is too large for the flight volume even at the least spacing: as for a short
      // fleet, track fewer points (the count that fits) and plan again.
      const int budget = TrackerPointBudget(ctx.Input("track").dir, ctx.project.drones);
      const int next = std::clamp(drones_that_fit, 1, budget - 1);
      if (drones_that_fit >= 1 && next < budget) {
        pipeline::StageOutcome retry;
        retry.retry = pipeline::UpstreamRetry{
            "track", "max_points", next,
            "the formation does not fit the flight volume of '" + params->vehicle_preset +
                "' even at the least spacing its envelope allows; about " +
                std::to_string(drones_that_fit) + " points would"};
        return retry;
      }
    }
    if (!planned) return tl::unexpected<Error>(planned.error());
    const int deficit = planned->summary.drone_deficit;
    const int fleet = ctx.project.drones;
    const int budget = TrackerPointBudget(ctx.Input("track").dir, fleet);
    if (deficit > 0 && !params->allow_extra_drones) {
      // The fleet loop, down: re-run the tracker with fewer points until the plan is feasible.
      // The pipeline honours the request (UpstreamRetry) and saves the new budget.
      const int next = NextTrackerPointBudget(budget, fleet, fleet + deficit);
      if (next < budget) {
        pipeline::StageOutcome retry;
        retry.retry =
            pipeline::UpstreamRetry{"track", "max_points", next,
                                    "the formation needs " + std::to_string(fleet + deficit) +
                                        " drones but the project has " + std::to_string(fleet) +
                                        " (K_miss = " + std::to_string(deficit) + ")"};
        return retry;
      }
      return MakeError(ErrorCode::kInfeasible,
                       "the formation needs " + std::to_string(fleet + deficit) +
                           " drones but the project has " + std::to_string(fleet) +
                           " (K_miss = " + std::to_string(deficit) +
                           ") even with a single tracked point; raise project.drones, or set "
                           "plan.allow_extra_drones=true");
    }
    // The fleet loop, up: spare drones at the busiest moment ask for more tracked points, up to
    // kMaxBudgetPerDrone points per drone of the fleet.
    const int airborne = PeakAirborne(planned->plan.show);
    Diagnostics extra;
    if (deficit == 0 && airborne < kFleetFillMin * fleet) {
      constexpr int kMaxBudgetPerDrone = 4;
      // No more points than the flight volume holds at the least spacing (with a margin): the
      // volume would send the budget straight back down.
      constexpr double kVolumeMargin = 0.9;
      const double room = kVolumeMargin * planned->summary.volume_capacity * budget;
      const int next = static_cast<int>(std::min<double>(
          {static_cast<double>(NextTrackerPointBudget(budget, fleet, std::max(1, airborne))),
           static_cast<double>(kMaxBudgetPerDrone) * fleet, std::floor(room)}));
      if (next > budget) {
        pipeline::StageOutcome retry;
        retry.retry = pipeline::UpstreamRetry{"track", "max_points", next,
                                              "only " + std::to_string(airborne) + " of the " +
                                                  std::to_string(fleet) +
                                                  " drones fly at the busiest moment with " +
                                                  std::to_string(budget) + " tracked points"};
        return retry;
      }
      extra.push_back(Diagnostic{
          Severity::kWarning, "plan.fleet-underused", std::nullopt, std::nullopt,
          std::to_string(airborne) + " of the " + std::to_string(fleet) +
              " drones fly at the busiest moment with " + std::to_string(budget) +
              " tracked points, and " +
              (room <= budget + 1.0
                   ? std::string("more would not fit the flight volume of '") +
                         params->vehicle_preset + "' at the least spacing its envelope allows"
                   : "the fleet loop asks for at most " + std::to_string(kMaxBudgetPerDrone) +
                         " points per drone") +
              "; lower project.drones, or pick a larger preset"});
    }
    if (auto saved = SaveShowPlan(planned->plan, ctx.output_dir, ctx.progress.Sub(0.9, 0.95));
        !saved) {
      return tl::unexpected<Error>(saved.error());
    }
    if (params->csv_rate_hz > 0.0) {
      if (auto csv = WriteCsv(planned->plan.show, params->csv_rate_hz, ctx.output_dir); !csv) {
        return tl::unexpected<Error>(csv.error());
      }
    }
    nlohmann::json summary = SummaryJson(planned->summary, planned->diagnostics);
    summary["airborne_at_peak"] = airborne;
    summary["fleet_at_peak"] = fleet > 0 ? static_cast<double>(airborne) / fleet : 0.0;
    if (auto w = WriteFileAtomic(ctx.output_dir / kSummaryFile, summary.dump(2)); !w) {
      return tl::unexpected<Error>(w.error());
    }
    pipeline::StageOutcome outcome;
    outcome.diagnostics = planned->diagnostics;
    outcome.diagnostics.insert(outcome.diagnostics.end(), extra.begin(), extra.end());
    outcome.diagnostics.push_back(
        Diagnostic{Severity::kInfo, "plan.summary", std::nullopt, planned->summary.show_duration_s,
                   std::to_string(planned->summary.drones_used) + " of " +
                       std::to_string(planned->summary.fleet_drones) + " drones fly, " +
                       std::to_string(planned->summary.transitions) + " transitions, " +
                       std::to_string(planned->summary.residual_conflicts) +
                       " residual conflicts; " + TempoLine(planned->summary)});
    ctx.progress.Report(1.0, "plan saved");
    return outcome;
  };
  stage.backends = {std::move(backend)};
  stage.default_backend = "flow";
  stage.describe = [](const std::filesystem::path& dir) -> Expected<nlohmann::json> {
    auto text = ReadFileToString(dir / kSummaryFile);
    if (!text) return tl::unexpected<Error>(text.error());
    auto j = nlohmann::json::parse(*text, nullptr, false);
    if (j.is_discarded()) {
      return MakeError(ErrorCode::kCorruptData, (dir / kSummaryFile).string() + " is not JSON");
    }
    j.erase("diagnostics");
    return j;
  };
  return stage;
}

}  // namespace swan::plan
