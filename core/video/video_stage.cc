#include "core/video/video_stage.h"

#include <nlohmann/json.hpp>

#include "core/common/hash.h"
#include "core/model/video.h"
#include "core/prompt/prompt_spec.h"
#include "core/video/comfyui_video.h"

namespace swan::video {
namespace fs = std::filesystem;

const ParamTable<ComfyParams>& ComfyParamTable() {
  static const auto table =
      ParamTable<ComfyParams>("comfy")
          .String("url", &ComfyParams::url, "ComfyUI server (comfyui backend)")
          .Bool("image_to_video", &ComfyParams::image_to_video,
                "T2I2V: generate a start frame first (the paper's choice); false: text-to-video")
          .String("image_workflow", &ComfyParams::image_workflow,
                  "Start-frame workflow in resources/comfyui/workflows.json")
          .String("video_workflow", &ComfyParams::video_workflow,
                  "Video workflow in resources/comfyui/workflows.json")
          .Int("width", &ComfyParams::width, "px", 64, 4096, "Generated width")
          .Int("height", &ComfyParams::height, "px", 64, 4096, "Generated height")
          .Int("frames", &ComfyParams::frames, "frames", 1, 1000, "Generated length")
          .Double("fps", &ComfyParams::fps, "Hz", 1.0, 120.0, "Generated frame rate")
          .Double("job_timeout_s", &ComfyParams::job_timeout_s, "s", 1.0, 86400.0,
                  "Time limit of one workflow, queueing included")
          .Double("request_timeout_s", &ComfyParams::request_timeout_s, "s", 1.0, 3600.0,
                  "Time limit of one HTTP request");
  return table;
}

const ParamTable<VideoParams>& VideoParamTable() {
  static const auto table = ParamTable<VideoParams>("video")
                                .Include(&VideoParams::studio, studio::StudioParamTable(), "")
                                .Bool("studio_from_prompt", &VideoParams::studio_from_prompt,
                                      "Studio: take subject, mocap, colours and background "
                                      "from the prompt (false: use the fields as set)")
                                .Include(&VideoParams::comfy, ComfyParamTable(), "comfy_")
                                .Include(&VideoParams::import, ImportParamTable(), "import_");
  return table;
}

namespace {

fs::path ResolveImportPath(const ImportParams& params, const fs::path& project_dir) {
  if (params.path.empty()) return {};
  const fs::path path(params.path);
  return path.is_absolute() ? path : project_dir / path;
}

Expected<pipeline::StageOutcome> SaveOutput(const Expected<Video>& video,
                                            const pipeline::StageContext& ctx) {
  if (!video) return tl::unexpected<Error>(video.error());
  if (auto saved = SaveVideo(*video, ctx.output_dir, ctx.progress.Sub(0.9, 1.0)); !saved) {
    return tl::unexpected<Error>(saved.error());
  }
  pipeline::StageOutcome outcome;
  outcome.diagnostics.push_back(Diagnostic{
      Severity::kInfo, "video.size", std::nullopt, std::nullopt,
      std::to_string(video->FrameCount()) + " frames of " + std::to_string(video->Width()) + "x" +
          std::to_string(video->Height()) + " at " + std::to_string(video->Fps()) + " fps"});
  return outcome;
}

}  // namespace

pipeline::StageDefinition VideoStageDefinition() {
  pipeline::StageDefinition stage;
  stage.name = "video";
  stage.title = "Reference video";
  stage.doc = "Generates or imports the reference video of the subject";
  stage.inputs = {"prompt"};
  stage.params = VideoParamTable().Schema();

  pipeline::StageBackend import;
  import.name = "import";
  import.doc = "A video file FFmpeg reads (MP4, MOV, MKV, WebM, ...): --video FILE";
  import.fingerprint = [](const nlohmann::json& json,
                          const fs::path& project_dir) -> Expected<std::string> {
    auto params = VideoParamTable().FromJson(json);
    if (!params) return tl::unexpected<Error>(params.error());
    const fs::path path = ResolveImportPath(params->import, project_dir);
    if (path.empty()) {
      return MakeError(ErrorCode::kInvalidParams,
                       "video.import_path is empty; give the file with `swan run --video FILE`");
    }
    return HashFile(path);
  };
  import.run = [](const pipeline::StageContext& ctx) -> Expected<pipeline::StageOutcome> {
    auto params = VideoParamTable().FromJson(ctx.params);
    if (!params) return tl::unexpected<Error>(params.error());
    return SaveOutput(ImportVideo(ResolveImportPath(params->import, ctx.project_dir),
                                  params->import, ctx.progress.Sub(0.0, 0.9)),
                      ctx);
  };

  pipeline::StageBackend comfy;
  comfy.name = "comfyui";
  comfy.doc = "Z-Image Turbo + Wan 2.2 on a ComfyUI server (needs a GPU server)";
  comfy.run = [](const pipeline::StageContext& ctx) -> Expected<pipeline::StageOutcome> {
    auto params = VideoParamTable().FromJson(ctx.params);
    if (!params) return tl::unexpected<Error>(params.error());
    auto prompt = LoadPromptSpec(ctx.Input("prompt").dir);
    if (!prompt) return tl::unexpected<Error>(prompt.error());
    const ComfyParams& c = params->comfy;
    ComfyVideoRequest request;
    request.server.url = c.url;
    request.server.job_timeout_s = c.job_timeout_s;
    request.server.request_timeout_s = c.request_timeout_s;
    request.image_to_video = c.image_to_video;
    request.image_workflow = c.image_workflow;
    request.video_workflow = c.video_workflow;
    request.seed = ctx.project.seed;
    request.width = c.width;
    request.height = c.height;
    request.frames = c.frames;
    request.fps = c.fps;
    const fs::path work = ctx.output_dir / "comfyui";
    std::error_code ec;
    fs::create_directories(work, ec);
    return SaveOutput(GenerateComfyVideo(*prompt, request, work, ctx.progress.Sub(0.0, 0.9)), ctx);
  };
  stage.backends = {std::move(import), std::move(comfy)};
  stage.default_backend = "import";
  return stage;
}

}  // namespace swan::video
