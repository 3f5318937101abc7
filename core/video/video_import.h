// Importing a user's video file (anything FFmpeg decodes) as the reference video, with trimming,
// resizing and frame-rate resampling, and limits that keep memory bounded.
#pragma once

#include <filesystem>

#include "core/common/error.h"
#include "core/common/params.h"
#include "core/common/progress.h"
#include "core/model/video.h"

namespace swan::video {

struct ImportParams {
  std::string path;          // the file; relative paths are relative to the project folder
  double start_s = 0.0;      // trim: first frame at or after this time
  double duration_s = 0.0;   // trim: this long; 0 = to the end
  double fps = 0.0;          // resample to this rate (nearest frame); 0 = keep the file's
  int width = 0;             // resize (height kept in proportion when 0); 0 = keep
  int height = 0;
  int max_frames = 241;      // refuse longer clips (after trimming and resampling)
  int max_side_px = 3840;    // refuse larger frames (after resizing)
};

const ParamTable<ImportParams>& ImportParamTable();

// kInvalidParams for an empty path or a clip over the limits (the message says which option to
// change); kNotFound / kCorruptData from the reader, naming the file.
Expected<Video> ImportVideo(const std::filesystem::path& path, const ImportParams& params,
                            const Progress& progress = {});

}  // namespace swan::video
