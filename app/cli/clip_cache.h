// Named studio clips for `swan eval` and `swan bench`: rendered once (video + ground truth) and
// kept in a cache folder, so evaluating several backends on one clip renders it once.
#pragma once

#include <filesystem>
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
  std::filesystem::path cache_dir = "out/clips";
};

// The folder a request is cached in: cache_dir/<name>-<W>x<H>-<frames>f.
std::filesystem::path ClipCacheDir(const ClipRequest& request);

// Loads the cached clip, or renders it (GL, off-screen) and saves it atomically (temporary folder,
// then rename) before returning it. kInvalidArgument for an unknown clip name or sizes out of
// range; kUnavailable without a GL context; kIo.
Expected<studio::StudioClip> LoadOrRenderStudioClip(const ClipRequest& request,
                                                    const Progress& progress = {});

}  // namespace swan::cli
