#include "core/track/track_stage.h"

#include <nlohmann/json.hpp>
#include <string>

#include "core/common/atomic_file.h"
#include "core/model/mask_sequence.h"
#include "core/model/track_set.h"
#include "core/model/video.h"
#include "core/track/metrics.h"
#include "core/track/tracker.h"

namespace swan::track {
namespace {

// Everything of a run that is deterministic (no timings), for track_metrics.json.
nlohmann::json StatsJson(const TrackStats& stats) {
  const TrackParams& r = stats.resolved;
  return {{"max_points", r.max_points},
          {"l_rho_px", stats.l_rho_px},
          {"d_crowd_px", stats.d_crowd_px},
          {"d_cov_px", stats.d_cov_px},
          {"r_repel_px", stats.r_repel_px},
          {"culled_crowd", stats.culled_crowd},
          {"culled_outlier", stats.culled_outlier},
          {"culled_occluded", stats.culled_occluded},
          {"inserted", stats.inserted},
          {"tracking_lag", stats.tracking_lag},
          {"resolved_params", TrackParamTable().ToJson(r)}};
}

Expected<pipeline::StageOutcome> Run(const pipeline::StageContext& ctx, bool persistent) {
  auto params = TrackParamTable().FromJson(ctx.params);
  if (!params) return tl::unexpected<Error>(params.error());
  if (params->max_points == 0) params->max_points = ctx.project.drones;
  params->seed = ctx.project.seed;
  auto video = LoadVideo(ctx.Input("video").dir, ctx.progress.Sub(0.0, 0.1));
  if (!video) return tl::unexpected<Error>(video.error());
  auto masks = LoadMaskSequence(ctx.Input("segment").dir, ctx.progress.Sub(0.1, 0.15));
  if (!masks) return tl::unexpected<Error>(masks.error());
  const Progress work = ctx.progress.Sub(0.15, 0.9);
  auto result = persistent ? TrackPersistent(*video, *masks, *params, work)
                           : TrackPoints(*video, *masks, *params, work);
  if (!result) return tl::unexpected<Error>(result.error());
  if (auto ok = SaveTrackSet(result->tracks, ctx.output_dir, ctx.progress.Sub(0.9, 0.95)); !ok) {
    return tl::unexpected<Error>(ok.error());
  }
  MetricsOptions options;
  options.d_cov_px = result->stats.d_cov_px;
  options.max_points = params->max_points;
  auto metrics = ComputeTrackMetrics(result->tracks, *masks, options);
  if (!metrics) return tl::unexpected<Error>(metrics.error());
  nlohmann::json out = MetricsToJson(*metrics, true);
  out["format"] = "swan-track-metrics";
  out["version"] = 1;
  out["backend"] = persistent ? "persistent" : "adaptive";
  out["tracker"] = StatsJson(result->stats);
  if (auto ok = WriteFileAtomic(ctx.output_dir / "track_metrics.json", out.dump(2)); !ok) {
    return tl::unexpected<Error>(ok.error());
  }
  pipeline::StageOutcome outcome;
  outcome.diagnostics = result->diagnostics;
  outcome.diagnostics.push_back(
      Diagnostic{Severity::kInfo, "track.summary", std::nullopt, std::nullopt,
                 std::to_string(result->tracks.segments.size()) + " segments, coverage mean " +
                     std::to_string(metrics->coverage_mean) + ", min " +
                     std::to_string(metrics->coverage_min)});
  if (metrics->coverage_min < 0.85) {
    outcome.diagnostics.push_back(Diagnostic{
        Severity::kWarning, "track.low-coverage", std::nullopt, std::nullopt,
        "some frame has only " + std::to_string(metrics->coverage_min) +
            " of the subject covered by points; raise track.max_points or track.coverage_factor"});
  }
  ctx.progress.Report(1.0, "tracking done");
  return outcome;
}

}  // namespace

pipeline::StageDefinition TrackStageDefinition() {
  pipeline::StageDefinition stage;
  stage.name = "track";
  stage.title = "Point tracking";
  stage.doc = "Adaptive point tracking (Algorithm 1): trajectory segments with colours";
  stage.inputs = {"video", "segment"};
  stage.params = TrackParamTable().Schema();

  pipeline::StageBackend adaptive;
  adaptive.name = "adaptive";
  adaptive.doc = "Algorithm 1: force field, culling and insertion over the flow estimator";
  adaptive.run = [](const pipeline::StageContext& ctx) { return Run(ctx, false); };
  pipeline::StageBackend persistent;
  persistent.name = "persistent";
  persistent.doc = "Baseline: frame-0 points advected by flow, never culled or inserted";
  persistent.run = [](const pipeline::StageContext& ctx) { return Run(ctx, true); };
  stage.backends = {std::move(adaptive), std::move(persistent)};
  stage.default_backend = "adaptive";
  stage.describe = [](const std::filesystem::path& dir) -> Expected<nlohmann::json> {
    auto tracks = LoadTrackSet(dir);
    if (!tracks) return tl::unexpected<Error>(tracks.error());
    nlohmann::json j = {{"segments", tracks->segments.size()},
                        {"frames", tracks->frame_count},
                        {"points", tracks->PointCount()},
                        {"width", tracks->width},
                        {"height", tracks->height}};
    return j;
  };
  return stage;
}

}  // namespace swan::track
