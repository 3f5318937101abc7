#include "core/segment/segment_stage.h"

#include <nlohmann/json.hpp>
#include <system_error>

#include "core/model/mask_sequence.h"
#include "core/model/video.h"
#include "core/prompt/prompt_spec.h"

namespace swan::segment {
namespace fs = std::filesystem;

const ParamTable<SegmentParams>& SegmentParamTable() {
  static const auto table = ParamTable<SegmentParams>("segment")
                                .Include(&SegmentParams::classical, ClassicalParamTable(), "")
                                .Include(&SegmentParams::isnet, IsnetParamTable(), "isnet_");
  return table;
}

namespace {

Expected<pipeline::StageOutcome> SaveResult(const SegmentResult& result,
                                            const pipeline::StageContext& ctx,
                                            const std::string& backend) {
  if (auto ok = SaveMaskSequence(result.masks, ctx.output_dir, ctx.progress.Sub(0.95, 1.0)); !ok) {
    return tl::unexpected<Error>(ok.error());
  }
  pipeline::StageOutcome outcome;
  outcome.diagnostics = result.diagnostics;
  int found = 0;
  for (int i = 0; i < result.masks.FrameCount(); ++i) found += result.masks.Area(i) > 0 ? 1 : 0;
  outcome.diagnostics.push_back(
      Diagnostic{Severity::kInfo, "segment.masks", std::nullopt, std::nullopt,
                 backend + ": subject found in " + std::to_string(found) + " of " +
                     std::to_string(result.masks.FrameCount()) + " frames"});
  return outcome;
}

}  // namespace

pipeline::StageDefinition SegmentStageDefinition() {
  pipeline::StageDefinition stage;
  stage.name = "segment";
  stage.title = "Segmentation";
  stage.doc = "Masks the primary subject in every frame";
  stage.inputs = {"prompt", "video"};
  stage.params = SegmentParamTable().Schema();

  pipeline::StageBackend classical;
  classical.name = "classical";
  classical.doc =
      "Background colour model + GrabCut + optical-flow temporal consistency (offline, fast)";
  classical.run = [](const pipeline::StageContext& ctx) -> Expected<pipeline::StageOutcome> {
    auto params = SegmentParamTable().FromJson(ctx.params);
    if (!params) return tl::unexpected<Error>(params.error());
    auto prompt = LoadPromptSpec(ctx.Input("prompt").dir);
    if (!prompt) return tl::unexpected<Error>(prompt.error());
    auto video = LoadVideo(ctx.Input("video").dir, ctx.progress.Sub(0.0, 0.1));
    if (!video) return tl::unexpected<Error>(video.error());
    auto result = SegmentClassical(*video, params->classical, prompt->segmentation_prompt,
                                   ctx.progress.Sub(0.1, 0.95));
    if (!result) return tl::unexpected<Error>(result.error());
    return SaveResult(*result, ctx, "classical");
  };

  pipeline::StageBackend isnet;
  isnet.name = "isnet";
  isnet.doc =
      "ISNet salient-object model (OpenCV DNN) on keyframes, flow between them; needs "
      "packaging/get-isnet-weights.sh";
  isnet.run = [](const pipeline::StageContext& ctx) -> Expected<pipeline::StageOutcome> {
    auto params = SegmentParamTable().FromJson(ctx.params);
    if (!params) return tl::unexpected<Error>(params.error());
    std::string configured = params->isnet.model_path;
    if (!configured.empty() && fs::path(configured).is_relative()) {
      configured = (ctx.project_dir / configured).string();
    }
    auto path = FindIsnetModel(configured);
    if (!path) return tl::unexpected<Error>(path.error());
    auto model = IsnetModel::Load(*path);
    if (!model) return tl::unexpected<Error>(model.error());
    auto video = LoadVideo(ctx.Input("video").dir, ctx.progress.Sub(0.0, 0.05));
    if (!video) return tl::unexpected<Error>(video.error());
    auto result = SegmentIsnet(*video, *model, params->isnet, ctx.progress.Sub(0.05, 0.95));
    if (!result) return tl::unexpected<Error>(result.error());
    return SaveResult(*result, ctx, "isnet");
  };
  // The weights are an input from outside the pipeline: replacing them re-runs the stage.
  isnet.fingerprint = [](const nlohmann::json& json,
                         const fs::path& project_dir) -> Expected<std::string> {
    auto params = SegmentParamTable().FromJson(json);
    if (!params) return tl::unexpected<Error>(params.error());
    std::string configured = params->isnet.model_path;
    if (!configured.empty() && fs::path(configured).is_relative()) {
      configured = (project_dir / configured).string();
    }
    auto path = FindIsnetModel(configured);
    if (!path) return tl::unexpected<Error>(path.error());
    std::error_code ec;
    const auto size = fs::file_size(*path, ec);
    return path->string() + ":" + std::to_string(ec ? 0 : size);
  };

  pipeline::StageBackend truth;
  truth.name = "truth";
  truth.doc = "The studio's ground-truth masks (studio videos only; for evaluation and tests)";
  truth.run = [](const pipeline::StageContext& ctx) -> Expected<pipeline::StageOutcome> {
    const fs::path dir = ctx.Input("video").dir / "ground_truth";
    std::error_code ec;
    if (!fs::exists(dir / "masks.json", ec)) {
      return MakeError(ErrorCode::kNotFound,
                       "segment (truth): the video artifact has no studio ground truth (" +
                           dir.string() +
                           " is missing); only the studio video backend provides it: use "
                           "segment.backend=classical or isnet for this video");
    }
    auto masks = LoadMaskSequence(dir, ctx.progress.Sub(0.0, 0.9));
    if (!masks) return tl::unexpected<Error>(masks.error().WithContext("segment (truth)"));
    SegmentResult result;
    result.masks = std::move(*masks);
    if (auto ok = CheckEmptyMasks(result.masks, 0.0, "truth",
                                  "the studio clip never shows its subject", result.diagnostics);
        !ok) {
      return tl::unexpected<Error>(ok.error());
    }
    return SaveResult(result, ctx, "truth");
  };

  stage.backends = {std::move(classical), std::move(isnet), std::move(truth)};
  stage.default_backend = "classical";
  stage.describe = [](const fs::path& dir) -> Expected<nlohmann::json> {
    auto masks = LoadMaskSequence(dir);
    if (!masks) return tl::unexpected<Error>(masks.error());
    int empty = 0;
    double area = 0.0;
    for (int i = 0; i < masks->FrameCount(); ++i) {
      empty += masks->Area(i) == 0 ? 1 : 0;
      area += masks->Area(i);
    }
    const double pixels = static_cast<double>(masks->Width()) * masks->Height();
    return nlohmann::json{{"frames", masks->FrameCount()},
                          {"width", masks->Width()},
                          {"height", masks->Height()},
                          {"empty_frames", empty},
                          {"mean_area_fraction",
                           masks->FrameCount() > 0 ? area / (pixels * masks->FrameCount()) : 0.0}};
  };
  return stage;
}

}  // namespace swan::segment
