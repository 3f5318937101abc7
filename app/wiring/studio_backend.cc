#include "app/wiring/studio_backend.h"

#include <nlohmann/json.hpp>

#include "core/common/hash.h"
#include "core/common/rng.h"
#include "core/model/video.h"
#include "core/prompt/prompt_spec.h"
#include "core/studio/studio_ground_truth.h"
#include "core/video/studio_mapping.h"
#include "core/video/video_stage.h"
#include "render/studio/studio_renderer.h"

namespace swan::app {
namespace {

// video.model_file as the studio reads it: relative paths are relative to the project folder.
std::filesystem::path ModelPath(const std::string& model_file,
                                const std::filesystem::path& project_dir) {
  const std::filesystem::path path(model_file);
  return path.is_absolute() ? path : project_dir / path;
}

}  // namespace

pipeline::StageBackend StudioVideoBackend() {
  pipeline::StageBackend backend;
  backend.name = "studio";
  backend.doc =
      "Offline studio: mocap humanoids, procedural animals or an animated 3D model file "
      "(video.subject=model, video.model_file) rendered with ground truth";
  // The model file's content joins the cache key, so editing the model re-renders the clip.
  backend.fingerprint = [](const nlohmann::json& json,
                           const std::filesystem::path& project_dir) -> Expected<std::string> {
    auto params = video::VideoParamTable().FromJson(json);
    if (!params) return tl::unexpected<Error>(params.error());
    if (params->studio.subject != studio::StudioSubject::kModel) return std::string();
    if (params->studio.model_file.empty()) return std::string();  // Validate reports it
    const std::filesystem::path path = ModelPath(params->studio.model_file, project_dir);
    std::error_code ec;
    if (!std::filesystem::is_regular_file(path, ec)) {
      return MakeError(ErrorCode::kNotFound, "video.model_file: model file " + path.string() +
                                                 " does not exist (relative paths are taken "
                                                 "from the project folder)");
    }
    return HashFile(path);
  };
  backend.run = [](const pipeline::StageContext& ctx) -> Expected<pipeline::StageOutcome> {
    auto params = video::VideoParamTable().FromJson(ctx.params);
    if (!params) return tl::unexpected<Error>(params.error());
    auto prompt = LoadPromptSpec(ctx.Input("prompt").dir);
    if (!prompt) return tl::unexpected<Error>(prompt.error());
    studio::StudioParams scene_params = params->studio;
    // A model file is filmed as it is: the prompt does not pick another subject for it.
    const bool model = scene_params.subject == studio::StudioSubject::kModel;
    if (model)
      scene_params.model_file = ModelPath(scene_params.model_file, ctx.project_dir).string();
    if (params->studio_from_prompt && !model) {
      auto mapped = video::StudioParamsFromPrompt(*prompt, scene_params);
      if (!mapped) return tl::unexpected<Error>(mapped.error());
      scene_params = *mapped;
    }
    // The project seed and the studio's own seed both vary the clip.
    constexpr std::uint64_t kSeedMask = (std::uint64_t{1} << 53) - 1;
    scene_params.seed =
        static_cast<std::int64_t>(Rng(static_cast<std::uint64_t>(ctx.project.seed))
                                      .Stream(static_cast<std::uint64_t>(params->studio.seed))
                                      .NextU64() &
                                  kSeedMask);
    ctx.progress.Report(0.0, "building the studio scene");
    auto scene = studio::BuildStudioScene(scene_params, ctx.progress.Sub(0.0, 0.05));
    if (!scene) return tl::unexpected<Error>(scene.error());
    auto clip = render::RenderStudioClip(*scene, ctx.progress.Sub(0.05, 0.8));
    if (!clip) return tl::unexpected<Error>(clip.error());
    if (auto ok = SaveVideo(clip->video, ctx.output_dir, ctx.progress.Sub(0.8, 0.9)); !ok) {
      return tl::unexpected<Error>(ok.error());
    }
    if (auto ok = studio::SaveStudioGroundTruth(clip->truth, ctx.output_dir / "ground_truth",
                                                ctx.progress.Sub(0.9, 1.0));
        !ok) {
      return tl::unexpected<Error>(ok.error());
    }
    pipeline::StageOutcome outcome;
    std::string what = std::string(studio::StudioSubjectName(scene_params.subject));
    if (scene_params.subject == studio::StudioSubject::kHumanoid) {
      what += " (" + scene_params.mocap_file + ")";
    }
    if (model) what += " (" + params->studio.model_file + ")";
    if (!scene_params.colors.empty()) what += ", colours: " + scene_params.colors;
    outcome.diagnostics.push_back(Diagnostic{
        Severity::kInfo, "video.studio", std::nullopt, std::nullopt,
        "studio " + what + ": " + std::to_string(clip->video.FrameCount()) + " frames of " +
            std::to_string(clip->video.Width()) + "x" + std::to_string(clip->video.Height())});
    return outcome;
  };
  return backend;
}

}  // namespace swan::app
