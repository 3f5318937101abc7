// `swan eval segment` (quality of a segmentation backend against studio ground truth) and
// `swan bench segment` (milliseconds per 1280x720 frame of the classical backend).
#include <chrono>
#include <cstdint>
#include <cstdio>
#include <iostream>
#include <memory>
#include <nlohmann/json.hpp>
#include <optional>
#include <string>
#include <vector>

#include "app/cli/clip_cache.h"
#include "app/cli/command_set.h"
#include "app/cli/commands.h"
#include "app/cli/render_command.h"
#include "core/common/rng.h"
#include "core/segment/classical.h"
#include "core/segment/isnet.h"
#include "core/segment/metrics.h"
#include "core/studio/studio_scene.h"

namespace swan::cli {
namespace {

// The targets for the classical backend (mean IoU over a clip).
constexpr double kPlainIouTarget = 0.92;
constexpr double kClutteredIouTarget = 0.85;
constexpr double kBenchTargetMsPerFrame = 60.0;

struct EvalSegmentOptions {
  std::string clip = "horse-gallop";
  std::string backend = "classical";
  std::string size;                         // empty: the clip's default
  int frames = 0;                           // 0: the clip's default
  std::optional<std::int64_t> studio_seed;  // none: the clip's own set
  std::string prompt;
  std::string cache_dir = "out/clips";
  std::string save_dir;
};

struct BenchSegmentOptions {
  std::string clip = "horse-gallop";
  std::string size = "1280x720";
  int frames = 24;
  std::string cache_dir = "out/clips";
};

bool IsCluttered(const std::string& clip) {
  const std::string suffix = "-cluttered";
  return clip.size() > suffix.size() &&
         clip.compare(clip.size() - suffix.size(), suffix.size(), suffix) == 0;
}

// The classical parameters with the command's `--segment.NAME=VALUE` overrides (the names and
// ranges of `swan params`); an override of another group, or of a name the classical backend
// does not have, is an error that names it.
Expected<segment::ClassicalParams> ClassicalParamsFrom(CLI::App* cmd) {
  auto overrides = ParseOverrides(cmd->remaining());
  if (!overrides) return tl::unexpected<Error>(overrides.error());
  const auto& table = segment::ClassicalParamTable();
  const std::string group = table.Group() + ".";
  nlohmann::json values = nlohmann::json::object();
  for (const auto& o : *overrides) {
    if (!o.name.starts_with(group)) {
      return MakeError(ErrorCode::kInvalidArgument,
                       "--" + o.name + ": only " + group +
                           "<name> parameters of the classical backend apply here (see `swan "
                           "params`)");
    }
    const std::string name = o.name.substr(group.size());
    const auto* param = table.Schema().Find(name);
    if (param == nullptr) {
      return MakeError(ErrorCode::kInvalidArgument,
                       "--" + o.name +
                           " is not a parameter of the classical backend (the backend itself is "
                           "--backend; see `swan params`)");
    }
    auto value = table.Schema().ParseText(name, o.value);
    if (!value) return tl::unexpected<Error>(value.error());
    values[param->name] = *value;
  }
  return table.FromJson(values);
}

Progress StderrProgress(const GlobalOptions& global, const std::string& what) {
  if (global.quiet || global.json) return {};
  auto last = std::make_shared<int>(-1);
  return Progress(
      [what, last](double fraction, std::string_view message) {
        const int pct = static_cast<int>(fraction * 100.0);
        if (pct / 10 == *last / 10 && pct != 100) return;
        *last = pct;
        std::fprintf(stderr, "%s: %3d%% %.*s\n", what.c_str(), pct,
                     static_cast<int>(message.size()), message.data());
      },
      CancelToken());
}

Expected<segment::SegmentResult> RunBackend(const std::string& backend,
                                            const segment::ClassicalParams& classical,
                                            const studio::StudioClip& clip,
                                            const std::string& prompt, const Progress& progress) {
  if (backend == "classical") {
    return segment::SegmentClassical(clip.video, classical, prompt, progress);
  }
  if (backend == "truth") {
    segment::SegmentResult result;
    result.masks = clip.truth.masks;
    return result;
  }
  if (backend == "isnet") {
    const segment::IsnetParams params;
    auto path = segment::FindIsnetModel(params.model_path);
    if (!path) return tl::unexpected<Error>(path.error());
    auto model = segment::IsnetModel::Load(*path);
    if (!model) return tl::unexpected<Error>(model.error());
    return segment::SegmentIsnet(clip.video, *model, params, progress);
  }
  return MakeError(ErrorCode::kInvalidArgument,
                   "--backend " + backend + " is unknown; use classical, isnet or truth");
}

int EvalSegment(const GlobalOptions& global, const EvalSegmentOptions& options, CLI::App* cmd) {
  auto classical = ClassicalParamsFrom(cmd);
  if (!classical) return ReportError(global, classical.error());
  ClipRequest request;
  request.cache_dir = options.cache_dir;
  request.frames = options.frames;
  if (options.studio_seed && (*options.studio_seed < 0 || *options.studio_seed > kMaxSeed)) {
    return ReportError(global, Error{ErrorCode::kInvalidArgument,
                                     "--studio-seed " + std::to_string(*options.studio_seed) +
                                         " is out of range; use an integer in [0, 2^53]"});
  }
  request.seed = options.studio_seed;
  if (!options.size.empty()) {
    auto size = ParseImageSize(options.size);
    if (!size) return ReportError(global, size.error());
    request.width_px = size->width;
    request.height_px = size->height;
  }
  std::vector<std::string> clips;
  if (options.clip == "all") {
    clips = studio::StudioClipNames();
  } else {
    clips = {options.clip};
  }
  nlohmann::json rows = nlohmann::json::array();
  bool all_met = true;
  for (const auto& name : clips) {
    request.name = name;
    auto clip = LoadOrRenderStudioClip(request, StderrProgress(global, name + " (clip)"));
    if (!clip) return ReportError(global, clip.error());
    const auto start = std::chrono::steady_clock::now();
    auto result = RunBackend(options.backend, *classical, *clip, options.prompt,
                             StderrProgress(global, name + " (" + options.backend + ")"));
    const double seconds =
        std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
    nlohmann::json row{{"clip", name},
                       {"backend", options.backend},
                       {"width", clip->video.Width()},
                       {"height", clip->video.Height()},
                       {"frames", clip->video.FrameCount()}};
    if (options.studio_seed) row["studio_seed"] = *options.studio_seed;
    const double target = IsCluttered(name) ? kClutteredIouTarget : kPlainIouTarget;
    row["target_mean_iou"] = target;
    if (!result) {
      // An all-empty result is a measured failure, not a reason to stop the table.
      row["error"] = {{"code", ErrorCodeName(result.error().code)},
                      {"message", result.error().message}};
      row["mean_iou"] = 0.0;
      row["meets_target"] = false;
      all_met = false;
      rows.push_back(row);
      if (!global.json) std::fprintf(stderr, "swan: %s\n", result.error().message.c_str());
      continue;
    }
    auto score = segment::ScoreSegmentation(result->masks, clip->truth.masks);
    if (!score) return ReportError(global, score.error());
    row["mean_iou"] = score->mean_iou;
    row["worst_iou"] = score->worst_iou;
    row["worst_frame"] = score->worst_frame;
    row["boundary_f"] = score->mean_boundary_f;
    row["boundary_tolerance_px"] = score->boundary_tolerance_px;
    row["empty_predicted_frames"] = score->empty_predicted_frames;
    row["empty_truth_frames"] = score->empty_truth_frames;
    row["ms_per_frame"] = 1000.0 * seconds / clip->video.FrameCount();
    row["frame_iou"] = score->frame_iou;
    row["frame_boundary_f"] = score->frame_boundary_f;
    row["meets_target"] = score->mean_iou >= target;
    all_met = all_met && score->mean_iou >= target;
    if (!options.save_dir.empty()) {
      if (auto ok = SaveMaskSequence(result->masks, std::filesystem::path(options.save_dir) / name);
          !ok) {
        return ReportError(global, ok.error());
      }
    }
    rows.push_back(row);
  }
  if (global.json) {
    if (clips.size() == 1) {
      std::cout << rows[0].dump(2) << "\n";
    } else {
      std::cout << nlohmann::json{{"backend", options.backend},
                                  {"clips", rows},
                                  {"all_meet_target", all_met}}
                       .dump(2)
                << "\n";
    }
    return 0;
  }
  if (options.studio_seed) {
    std::printf("studio seed %lld: the clips filmed on a set dressed otherwise than their own\n",
                static_cast<long long>(*options.studio_seed));
  }
  std::printf("%-22s %9s %9s %9s %7s %9s %7s\n", "clip", "mean IoU", "worst IoU", "bound. F",
              "target", "ms/frame", "met");
  for (const auto& row : rows) {
    std::printf("%-22s %9.4f %9.4f %9.4f %7.2f %9.1f %7s\n", row["clip"].get<std::string>().c_str(),
                row.value("mean_iou", 0.0), row.value("worst_iou", 0.0),
                row.value("boundary_f", 0.0), row["target_mean_iou"].get<double>(),
                row.value("ms_per_frame", 0.0), row["meets_target"].get<bool>() ? "yes" : "no");
  }
  return 0;
}

int BenchSegment(const GlobalOptions& global, const BenchSegmentOptions& options, CLI::App* cmd) {
  auto classical = ClassicalParamsFrom(cmd);
  if (!classical) return ReportError(global, classical.error());
  auto size = ParseImageSize(options.size);
  if (!size) return ReportError(global, size.error());
  ClipRequest request;
  request.name = options.clip;
  request.width_px = size->width;
  request.height_px = size->height;
  request.frames = options.frames;
  request.cache_dir = options.cache_dir;
  auto clip = LoadOrRenderStudioClip(request, StderrProgress(global, options.clip + " (clip)"));
  if (!clip) return ReportError(global, clip.error());
  const auto start = std::chrono::steady_clock::now();
  auto result = segment::SegmentClassical(clip->video, *classical, "");
  const double seconds =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  if (!result) return ReportError(global, result.error());
  const double ms = 1000.0 * seconds / clip->video.FrameCount();
  if (global.json) {
    std::cout << nlohmann::json{{"bench", "segment"},
                                {"backend", "classical"},
                                {"clip", options.clip},
                                {"width", clip->video.Width()},
                                {"height", clip->video.Height()},
                                {"frames", clip->video.FrameCount()},
                                {"ms_per_frame", ms},
                                {"target_ms_per_frame", kBenchTargetMsPerFrame}}
                     .dump(2)
              << "\n";
  } else {
    std::printf("segment classical, %s %dx%d, %d frames: %.1f ms per frame (target %.0f)\n",
                options.clip.c_str(), clip->video.Width(), clip->video.Height(),
                clip->video.FrameCount(), ms, kBenchTargetMsPerFrame);
  }
  return 0;
}

}  // namespace

void AddSegmentCommands(CommandSet& set) {
  auto eval = std::make_shared<EvalSegmentOptions>();
  auto* eval_cmd = set.eval->add_subcommand(
      "segment",
      "Mean IoU, worst-frame IoU and boundary F of a segmentation backend on a studio "
      "clip (targets: 0.92 plain, 0.85 cluttered)");
  set.add_global_flags(eval_cmd);
  eval_cmd->add_option("--clip", eval->clip, "A named studio clip, or `all`")
      ->capture_default_str();
  eval_cmd->add_option("--backend", eval->backend, "classical, isnet or truth")
      ->capture_default_str();
  eval_cmd->add_option("-s,--size", eval->size, "Clip size WIDTHxHEIGHT (default: the clip's)");
  eval_cmd->add_option("--frames", eval->frames, "Clip length (default: the clip's)");
  eval_cmd->add_option("--studio-seed", eval->studio_seed,
                       "Film the clip on a set dressed from this studio seed (other props and "
                       "textures; default: the clip's own set, seed 1)");
  eval_cmd->add_option("--prompt", eval->prompt, "Segmentation prompt (\"a white horse\")");
  eval_cmd->add_option("--cache", eval->cache_dir, "Folder of rendered clips")
      ->capture_default_str();
  eval_cmd->add_option("--save-masks", eval->save_dir, "Also write the masks to DIR/<clip>");
  GlobalOptions* global = set.global;
  eval_cmd->allow_extras();
  eval_cmd->footer("Classical parameters: --segment.NAME=VALUE (see `swan params`).");
  set.Handle(eval_cmd, [global, eval, eval_cmd] { return EvalSegment(*global, *eval, eval_cmd); });

  auto bench = std::make_shared<BenchSegmentOptions>();
  auto* bench_cmd = set.bench->add_subcommand(
      "segment", "Milliseconds per frame of the classical segmenter (target: 60 ms at 1280x720)");
  set.add_global_flags(bench_cmd);
  bench_cmd->add_option("--clip", bench->clip, "A named studio clip")->capture_default_str();
  bench_cmd->add_option("-s,--size", bench->size, "Frame size WIDTHxHEIGHT")->capture_default_str();
  bench_cmd->add_option("--frames", bench->frames, "Frames measured")->capture_default_str();
  bench_cmd->add_option("--cache", bench->cache_dir, "Folder of rendered clips")
      ->capture_default_str();
  bench_cmd->allow_extras();
  bench_cmd->footer("Classical parameters: --segment.NAME=VALUE (see `swan params`).");
  set.Handle(bench_cmd,
             [global, bench, bench_cmd] { return BenchSegment(*global, *bench, bench_cmd); });
}

}  // namespace swan::cli
