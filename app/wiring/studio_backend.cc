#include "app/wiring/studio_backend.h"

#include <nlohmann/json.hpp>

#include "core/common/rng.h"
#include "core/model/video.h"
#include "core/prompt/prompt_spec.h"
#include "core/studio/studio_ground_truth.h"
#include "core/video/studio_mapping.h"
#include "core/video/video_stage.h"
#include "render/studio/studio_renderer.h"

namespace swan::app {

pipeline::StageBackend StudioVideoBackend() {
  pipeline::StageBackend backend;
  backend.name = "studio";
  backend.doc = "Offline studio: mocap humanoids and procedural animals rendered with ground truth";
  backend.run = [](const pipeline::StageContext& ctx) -> Expected<pipeline::StageOutcome> {
    auto params = video::VideoParamTable().FromJson(ctx.params);
    if (!params) return tl::unexpected<Error>(params.error());
    auto prompt = LoadPromptSpec(ctx.Input("prompt").dir);
    if (!prompt) return tl::unexpected<Error>(prompt.error());
    studio::StudioParams scene_params = params->studio;
    if (params->studio_from_prompt) {
      auto mapped = video::StudioParamsFromPrompt(*prompt, scene_params);
      if (!mapped) return tl::unexpected<Error>(mapped.error());
      scene_params = *mapped;
    }
    // The project seed and the studio's own seed both vary the clip.
    constexpr std::uint64_t kSeedMask = (std::uint64_t{1} << 53) - 1;
    scene_params.seed = static_cast<std::int64_t>(
        Rng(static_cast<std::uint64_t>(ctx.project.seed))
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
