// Named studio clips for `swan eval` and `swan bench`: rendered once (video + ground truth) and
// kept in a cache folder, so evaluating several backends on one clip renders it once.
#pragma once

#include <cstdint>
#include <filesystem>
#include <optional>
#include <string>

#include "core/common/error.h"
#include "core/common/progress.h"
#include "core/studio/studio_ground_truth.h"

namespace swan::cli {

struct ClipRequest {
  std::string name;   // one of studio::StudioClipNames()
  int width_px = 0;   // 0: the clip's default (1280)
  int height_px = 0;  // 0: the clip's default (720)
  int frames = 0;     // 0: the clip's default (81)
  // The studio seed (StudioParams::seed: the props, their places and textures); none: the clip's
  // own. Another seed films the same subject and camera on a set dressed otherwise, a check
  // beyond the clips a method was tuned on.
  std::optional<std::int64_t> seed;
  std::filesystem::path cache_dir = "out/clips";
};

// The folder a request is cached in: cache_dir/<name>-<W>x<H>-<frames>f, with -seed<S> after it
// for a studio seed of the request's own.
std::filesystem::path ClipCacheDir(const ClipRequest& request);

// Loads the cached clip, or renders it (GL, off-screen) and saves it atomically (temporary folder,
// then rename) before returning it. kInvalidArgument for an unknown clip name or sizes out of
// range (the seed's: StudioParams::Validate); kUnavailable without a GL context; kIo.
Expected<studio::StudioClip> LoadOrRenderStudioClip(const ClipRequest& request,
                                                    const Progress& progress = {});

}  // namespace swan::cli
