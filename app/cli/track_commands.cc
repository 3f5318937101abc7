// `swan eval track` (the adaptive tracker and the persistent baseline on a studio clip, scored
// against its ground truth) and `swan bench track` (the tracker's time on a 1280x720 clip).
#include <tbb/global_control.h>

#include <cstdio>
#include <iostream>
#include <memory>
#include <nlohmann/json.hpp>
#include <string>

#include "app/cli/clip_cache.h"
#include "app/cli/command_set.h"
#include "app/cli/render_command.h"
#include "core/track/metrics.h"
#include "core/track/tracker.h"

namespace swan::cli {
namespace {

struct EvalTrackOptions {
  std::string clip;
  int drones = 500;
  std::string size;  // empty: the clip's default
  int frames = 0;    // 0: the clip's default
  std::string masks = "truth";
  std::string flow = "dis";
  std::string cache_dir = "out/clips";
};

struct BenchTrackOptions {
  std::string clip = "horse-gallop";
  int drones = 2000;
  std::string size = "1280x720";
  int frames = 81;
  std::string flow = "dis";
  std::string cache_dir = "out/clips";
};

Expected<track::FlowMethod> ParseFlow(const std::string& name) {
  if (name == "dis") return track::FlowMethod::kDis;
  if (name == "pyrlk") return track::FlowMethod::kPyrLk;
  if (name == "rlof") return track::FlowMethod::kRlof;
  return MakeError(ErrorCode::kInvalidArgument,
                   "--flow " + name + " is not a flow estimator; use dis, pyrlk or rlof");
}

Expected<studio::StudioClip> LoadClip(const std::string& name, const std::string& size, int frames,
                                      const std::string& cache_dir) {
  ClipRequest request;
  request.name = name;
  request.frames = frames;
  request.cache_dir = cache_dir;
  if (!size.empty()) {
    auto parsed = ParseImageSize(size);
    if (!parsed) return tl::unexpected<Error>(parsed.error());
    request.width_px = parsed->width;
    request.height_px = parsed->height;
  }
  return LoadOrRenderStudioClip(request);
}

nlohmann::json TimingsJson(const track::TrackTimings& t) {
  return {{"total_s", t.total_s},   {"init_s", t.init_s},       {"flow_s", t.flow_s},
          {"forces_s", t.forces_s}, {"culling_s", t.culling_s}, {"insertion_s", t.insertion_s},
          {"colour_s", t.colour_s}};
}

Expected<nlohmann::json> Evaluate(const studio::StudioClip& clip, const track::TrackParams& params,
                                  bool persistent, double d_cov_px) {
  auto result = persistent ? track::TrackPersistent(clip.video, clip.truth.masks, params)
                           : track::TrackPoints(clip.video, clip.truth.masks, params);
  if (!result) return tl::unexpected<Error>(result.error());
  track::MetricsOptions options;
  // Both trackers are scored with the same coverage radius, the adaptive tracker's d_cov.
  options.d_cov_px = d_cov_px > 0.0 ? d_cov_px : result->stats.d_cov_px;
  options.max_points = params.max_points;
  auto metrics = track::ComputeTrackMetrics(result->tracks, clip.truth.masks, options);
  if (!metrics) return tl::unexpected<Error>(metrics.error());
  if (!clip.truth.surface.empty()) {
    if (auto ok =
            track::AddGroundTruthMetrics(result->tracks, clip.truth.surface, options, *metrics);
        !ok) {
      return tl::unexpected<Error>(ok.error());
    }
  }
  nlohmann::json j = track::MetricsToJson(*metrics, false);
  j["d_cov_px"] = options.d_cov_px;
  j["l_rho_px"] = result->stats.l_rho_px;
  j["tracking_lag"] =
      persistent ? nlohmann::json(nullptr) : nlohmann::json(result->stats.tracking_lag);
  j["inserted"] = result->stats.inserted;
  j["culled_crowd"] = result->stats.culled_crowd;
  j["culled_outlier"] = result->stats.culled_outlier;
  j["culled_occluded"] = result->stats.culled_occluded;
  j["timings"] = TimingsJson(result->stats.timings);
  return j;
}

std::string Cell(const nlohmann::json& v) {
  if (v.is_null()) return "-";
  char buf[32];
  if (v.is_number_integer()) {
    std::snprintf(buf, sizeof(buf), "%lld", static_cast<long long>(v.get<std::int64_t>()));
  } else {
    std::snprintf(buf, sizeof(buf), "%.4g", v.get<double>());
  }
  return buf;
}

int EvalTrack(const GlobalOptions& global, const EvalTrackOptions& o) {
  if (o.masks != "truth") {
    return ReportError(global, Error{ErrorCode::kUnavailable,
                                     "--masks " + o.masks +
                                         " is not available yet; use --masks truth (the studio's "
                                         "ground-truth masks)"});
  }
  if (o.drones < 1 || o.drones > 100000) {
    return ReportError(global,
                       Error{ErrorCode::kInvalidArgument, "--drones must be in [1, 100000]"});
  }
  auto flow = ParseFlow(o.flow);
  if (!flow) return ReportError(global, flow.error());
  auto clip = LoadClip(o.clip, o.size, o.frames, o.cache_dir);
  if (!clip) return ReportError(global, clip.error());
  track::TrackParams params;
  params.max_points = o.drones;
  params.flow.method = *flow;
  auto ours = Evaluate(*clip, params, false, 0.0);
  if (!ours) return ReportError(global, ours.error());
  auto baseline = Evaluate(*clip, params, true, (*ours)["d_cov_px"].get<double>());
  if (!baseline) return ReportError(global, baseline.error());
  const nlohmann::json out = {{"clip", o.clip},
                              {"drones", o.drones},
                              {"width", clip->video.Width()},
                              {"height", clip->video.Height()},
                              {"frames", clip->video.FrameCount()},
                              {"fps", clip->video.Fps()},
                              {"masks", o.masks},
                              {"flow", o.flow},
                              {"adaptive", *ours},
                              {"persistent", *baseline}};
  if (global.json) {
    std::cout << out.dump(2) << "\n";
    return 0;
  }
  std::printf("track eval: %s, %d drones, %dx%d, %d frames, flow %s, %s masks\n", o.clip.c_str(),
              o.drones, clip->video.Width(), clip->video.Height(), clip->video.FrameCount(),
              o.flow.c_str(), o.masks.c_str());
  std::printf("  %-20s %12s %12s\n", "metric", "adaptive", "persistent");
  for (const char* key : {"coverage_mean", "coverage_min", "active_ratio_mean", "active_ratio_min",
                          "churn_per_point_s", "uniformity_cv", "drift_median_px", "drift_mean_px",
                          "drift_p90_px", "part_jump_rate", "segments", "tracking_lag"}) {
    std::printf("  %-20s %12s %12s\n", key, Cell((*ours)[key]).c_str(),
                Cell((*baseline)[key]).c_str());
  }
  std::printf("  %-20s %12s %12s\n", "time_s", Cell((*ours)["timings"]["total_s"]).c_str(),
              Cell((*baseline)["timings"]["total_s"]).c_str());
  return 0;
}

int BenchTrack(const GlobalOptions& global, const BenchTrackOptions& o) {
  auto flow = ParseFlow(o.flow);
  if (!flow) return ReportError(global, flow.error());
  auto clip = LoadClip(o.clip, o.size, o.frames, o.cache_dir);
  if (!clip) return ReportError(global, clip.error());
  track::TrackParams params;
  params.max_points = o.drones;
  params.flow.method = *flow;
  auto result = track::TrackPoints(clip->video, clip->truth.masks, params);
  if (!result) return ReportError(global, result.error());
  const track::TrackTimings& t = result->stats.timings;
  const int threads = static_cast<int>(
      tbb::global_control::active_value(tbb::global_control::max_allowed_parallelism));
  if (global.json) {
    std::cout << nlohmann::json{{"benchmark", "track"},
                                {"clip", o.clip},
                                {"drones", o.drones},
                                {"width", clip->video.Width()},
                                {"height", clip->video.Height()},
                                {"frames", clip->video.FrameCount()},
                                {"flow", o.flow},
                                {"dis_preset", track::DisPresetName(params.flow.dis_preset)},
                                {"segments", result->tracks.segments.size()},
                                {"timings", TimingsJson(t)},
                                {"target_s", 60.0},
                                {"cpu_threads", threads}}
                     .dump(2)
              << "\n";
    return 0;
  }
  std::printf("track: %d drones, %s %dx%d, %d frames, flow %s%s%s, %d CPU threads\n", o.drones,
              o.clip.c_str(), clip->video.Width(), clip->video.Height(), clip->video.FrameCount(),
              o.flow.c_str(), *flow == track::FlowMethod::kDis ? " preset " : "",
              *flow == track::FlowMethod::kDis ? track::DisPresetName(params.flow.dis_preset) : "",
              threads);
  std::printf("  total      %8.2f s (target 60 s)\n", t.total_s);
  std::printf("  init       %8.2f s (l_rho and initial CVT)\n", t.init_s);
  std::printf("  flow       %8.2f s\n", t.flow_s);
  std::printf("  forces     %8.2f s\n", t.forces_s);
  std::printf("  culling    %8.2f s\n", t.culling_s);
  std::printf("  insertion  %8.2f s\n", t.insertion_s);
  std::printf("  colours    %8.2f s\n", t.colour_s);
  std::printf("  segments   %8zu\n", result->tracks.segments.size());
  return 0;
}

}  // namespace

void AddTrackCommands(CommandSet& set) {
  auto eval = std::make_shared<EvalTrackOptions>();
  auto* eval_cmd = set.eval->add_subcommand(
      "track", "Adaptive tracker vs the persistent baseline on a studio clip, against its truth");
  set.add_global_flags(eval_cmd);
  eval_cmd->add_option("--clip", eval->clip, "Studio clip (horse-gallop, whale-breach, ...)")
      ->required();
  eval_cmd->add_option("--drones", eval->drones, "K_max, the number of drones")
      ->capture_default_str();
  eval_cmd->add_option("-s,--size", eval->size, "Clip size WIDTHxHEIGHT (default: the clip's)");
  eval_cmd->add_option("--frames", eval->frames, "Clip length (default: the clip's)");
  eval_cmd->add_option("--masks", eval->masks, "Segmentation: truth (studio ground truth)")
      ->capture_default_str();
  eval_cmd->add_option("--flow", eval->flow, "psi_T: dis, pyrlk or rlof")->capture_default_str();
  eval_cmd->add_option("--clip-cache", eval->cache_dir, "Folder of rendered clips")
      ->capture_default_str();
  GlobalOptions* global = set.global;
  set.Handle(eval_cmd, [global, eval] { return EvalTrack(*global, *eval); });

  auto bench = std::make_shared<BenchTrackOptions>();
  auto* bench_cmd = set.bench->add_subcommand(
      "track",
      "Seconds to track a studio clip, split into flow, forces, culling and insertion "
      "(target: 60 s for 2000 drones, 81 frames of 1280x720)");
  set.add_global_flags(bench_cmd);
  bench_cmd->add_option("--clip", bench->clip, "Studio clip")->capture_default_str();
  bench_cmd->add_option("--drones", bench->drones, "K_max")->capture_default_str();
  bench_cmd->add_option("-s,--size", bench->size, "Clip size WIDTHxHEIGHT")->capture_default_str();
  bench_cmd->add_option("--frames", bench->frames, "Clip length")->capture_default_str();
  bench_cmd->add_option("--flow", bench->flow, "psi_T: dis, pyrlk or rlof")->capture_default_str();
  bench_cmd->add_option("--clip-cache", bench->cache_dir, "Folder of rendered clips")
      ->capture_default_str();
  set.Handle(bench_cmd, [global, bench] { return BenchTrack(*global, *bench); });
}

}  // namespace swan::cli
