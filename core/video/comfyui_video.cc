#include "core/video/comfyui_video.h"

#include "core/common/atomic_file.h"
#include "core/media/video_reader.h"
#include "core/video/comfyui_workflow.h"

namespace swan::video {
namespace fs = std::filesystem;

namespace {

// Runs one workflow and downloads its first output with one of `extensions`.
Expected<std::string> RunWorkflow(ComfyClient& client, const ComfyWorkflow& workflow,
                                  const std::vector<std::string>& extensions,
                                  const Progress& progress) {
  auto id = client.Queue(workflow.graph);
  if (!id) return tl::unexpected<Error>(id.error());
  auto outputs = client.Wait(*id, progress);
  if (!outputs) return tl::unexpected<Error>(outputs.error());
  auto file = FindComfyOutput(*outputs, extensions);
  if (!file) return tl::unexpected<Error>(file.error().WithContext("workflow " + workflow.name));
  return client.Download(*file);
}

Expected<void> SetAll(ComfyWorkflow& workflow, const nlohmann::json& values) {
  for (const auto& [name, value] : values.items()) {
    if (!workflow.Has(name)) continue;  // e.g. T2V workflows have no start image
    if (auto ok = workflow.Set(name, value); !ok) return ok;
  }
  return {};
}

}  // namespace

Expected<Video> GenerateComfyVideo(const PromptSpec& prompt, const ComfyVideoRequest& request,
                                   const fs::path& work_dir, const Progress& progress) {
  ComfyClient client(request.server);
  const std::string prefix = "swan-" + std::to_string(request.seed);
  std::string start_image;
  if (request.image_to_video) {
    auto image_workflow = LoadShippedComfyWorkflow(request.image_workflow);
    if (!image_workflow) return tl::unexpected<Error>(image_workflow.error());
    if (auto ok = SetAll(*image_workflow, {{"positive_prompt", prompt.ImagePrompt()},
                                           {"seed", request.seed},
                                           {"width", request.width},
                                           {"height", request.height},
                                           {"filename_prefix", prefix + "-start"}});
        !ok) {
      return tl::unexpected<Error>(ok.error());
    }
    progress.Report(0.0, "ComfyUI: start frame");
    auto png = RunWorkflow(client, *image_workflow, {".png"}, progress.Sub(0.0, 0.2));
    if (!png) return tl::unexpected<Error>(png.error());
    if (auto saved = WriteFileAtomic(work_dir / "start_frame.png", std::string_view(*png)); !saved) {
      return tl::unexpected<Error>(saved.error());
    }
    auto uploaded = client.UploadImage(*png, prefix + "-start.png");
    if (!uploaded) return tl::unexpected<Error>(uploaded.error());
    start_image = *uploaded;
  }
  auto video_workflow = LoadShippedComfyWorkflow(request.video_workflow);
  if (!video_workflow) return tl::unexpected<Error>(video_workflow.error());
  if (request.image_to_video && !video_workflow->Has("start_image")) {
    return MakeError(ErrorCode::kInvalidParams,
                     "video.comfy_video_workflow = \"" + request.video_workflow +
                         "\" takes no start image; choose an image-to-video workflow or set "
                         "--video.comfy-image-to-video=false");
  }
  nlohmann::json values = {{"positive_prompt", prompt.VideoPrompt()},
                           {"seed", request.seed},
                           {"width", request.width},
                           {"height", request.height},
                           {"length", request.frames},
                           {"fps", request.fps},
                           {"filename_prefix", prefix}};
  if (!start_image.empty()) values["start_image"] = start_image;
  if (auto ok = SetAll(*video_workflow, values); !ok) return tl::unexpected<Error>(ok.error());
  progress.Report(0.2, "ComfyUI: video");
  auto mp4 = RunWorkflow(client, *video_workflow, {".mp4", ".webm", ".mov"},
                         progress.Sub(0.2, 0.9));
  if (!mp4) return tl::unexpected<Error>(mp4.error());
  const fs::path video_path = work_dir / "video.mp4";
  if (auto saved = WriteFileAtomic(video_path, std::string_view(*mp4)); !saved) {
    return tl::unexpected<Error>(saved.error());
  }
  auto video = media::ReadVideoFile(video_path, {}, progress.Sub(0.9, 1.0));
  if (!video) return tl::unexpected<Error>(video.error().WithContext("ComfyUI's output"));
  return video;
}

}  // namespace swan::video
