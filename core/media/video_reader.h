// Reads a video file (anything FFmpeg decodes: MP4/H.264, MOV, MKV, WebM, AVI, ...) into a Video
// of 8-bit BGR frames, for importing user footage and for checking written previews.
//
// Broken input is rejected, never half-read: a missing file is kNotFound; a file that is not a
// video, has no video stream, is truncated (fewer frames decode than its index promises, or a
// packet is cut short) or fails to decode is kCorruptData, each naming the file. FFmpeg's own
// log output is silenced (see video_writer.h).
#pragma once

#include <cstddef>
#include <filesystem>

#include "core/common/error.h"
#include "core/common/progress.h"
#include "core/model/video.h"

namespace swan::media {

struct VideoReadLimits {
  // Decode at most this many frames (from the start); later frames are not read. >= 1.
  int max_frames = 100000;
  // Fail (kInvalidArgument) instead of holding more than this many bytes of decoded pixels
  // (Video::MemoryBytes()); the default allows about 13 minutes of 720p at 16 fps.
  std::size_t max_bytes = std::size_t{4} << 30;
  // Fail (kInvalidArgument) for frames wider or taller than this.
  int max_side_px = 8192;
};

// Reads `path` as described above, reporting progress per frame and honouring cancellation
// (kCancelled). The clip's rate is the stream's average frame rate.
Expected<Video> ReadVideoFile(const std::filesystem::path& path, const VideoReadLimits& limits = {},
                              const Progress& progress = {});

}  // namespace swan::media
