#include "app/cli/clip_cache.h"

#include <system_error>

#include "core/studio/studio_scene.h"
#include "render/studio/studio_renderer.h"

namespace swan::cli {
namespace {

Expected<studio::StudioParams> RequestParams(const ClipRequest& request) {
  auto params = studio::StudioClipParams(request.name);
  if (!params) return params;
  if (request.width_px != 0) params->width_px = request.width_px;
  if (request.height_px != 0) params->height_px = request.height_px;
  if (request.frames != 0) params->frames = request.frames;
  if (request.seed) params->seed = *request.seed;
  if (params->width_px < 16 || params->width_px > 7680 || params->height_px < 16 ||
      params->height_px > 4320 || params->frames < 1 || params->frames > 10000) {
    return MakeError(ErrorCode::kInvalidArgument,
                     "clip size " + std::to_string(params->width_px) + "x" +
                         std::to_string(params->height_px) + " with " +
                         std::to_string(params->frames) +
                         " frames is out of range (16x16 to 7680x4320, 1 to 10000 frames)");
  }
  if (auto ok = params->Validate(); !ok) return tl::unexpected<Error>(ok.error());
  return params;
}

}  // namespace

std::filesystem::path ClipCacheDir(const ClipRequest& request) {
  auto params = studio::StudioClipParams(request.name);
  const int w = request.width_px != 0 ? request.width_px : (params ? params->width_px : 0);
  const int h = request.height_px != 0 ? request.height_px : (params ? params->height_px : 0);
  const int f = request.frames != 0 ? request.frames : (params ? params->frames : 0);
  std::string name = request.name + "-" + std::to_string(w) + "x" + std::to_string(h) + "-" +
                     std::to_string(f) + "f";
  if (request.seed) name += "-seed" + std::to_string(*request.seed);
  return request.cache_dir / name;
}

Expected<studio::StudioClip> LoadOrRenderStudioClip(const ClipRequest& request,
                                                    const Progress& progress) {
  auto params = RequestParams(request);
  if (!params) return tl::unexpected<Error>(params.error());
  const std::filesystem::path dir = ClipCacheDir(request);
  std::error_code ec;
  if (std::filesystem::exists(dir / "ground_truth" / "ground_truth.json", ec)) {
    auto cached = studio::LoadStudioClip(dir, progress);
    if (cached) return cached;
    // A damaged cache entry is rendered again below.
  }
  progress.Report(0.0, "rendering studio clip " + request.name);
  auto scene = studio::BuildStudioScene(*params, progress.Sub(0.0, 0.05));
  if (!scene) return tl::unexpected<Error>(scene.error());
  auto clip = render::RenderStudioClip(*scene, progress.Sub(0.05, 0.85));
  if (!clip) return clip;
  std::filesystem::path tmp = dir;
  tmp += ".tmp";
  std::filesystem::remove_all(tmp, ec);
  if (auto ok = studio::SaveStudioClip(*clip, tmp, progress.Sub(0.85, 1.0)); !ok) {
    std::filesystem::remove_all(tmp, ec);
    return tl::unexpected<Error>(ok.error());
  }
  std::filesystem::remove_all(dir, ec);
  std::filesystem::rename(tmp, dir, ec);
  if (ec) {
    return MakeError(ErrorCode::kIo,
                     "cannot move the rendered clip into " + dir.string() + ": " + ec.message());
  }
  return clip;
}

}  // namespace swan::cli
