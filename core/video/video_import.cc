#include "core/video/video_import.h"

#include <cmath>
#include <opencv2/imgproc.hpp>

#include "core/media/video_reader.h"

namespace swan::video {

const ParamTable<ImportParams>& ImportParamTable() {
  static const auto table =
      ParamTable<ImportParams>("import")
          .String("path", &ImportParams::path,
                  "Video file to import (import backend); relative to the project folder")
          .Double("start_s", &ImportParams::start_s, "s", 0.0, 86400.0, "Trim: start time")
          .Double("duration_s", &ImportParams::duration_s, "s", 0.0, 86400.0,
                  "Trim: length to keep; 0 keeps the rest")
          .Double("fps", &ImportParams::fps, "Hz", 0.0, 240.0,
                  "Resample to this frame rate; 0 keeps the file's")
          .Int("width", &ImportParams::width, "px", 0, 8192,
               "Resize to this width (height in proportion when 0); 0 keeps the size")
          .Int("height", &ImportParams::height, "px", 0, 8192, "Resize to this height; 0 keeps")
          .Int("max_frames", &ImportParams::max_frames, "frames", 1, 10000,
               "Refuse clips longer than this after trimming and resampling")
          .Int("max_side_px", &ImportParams::max_side_px, "px", 16, 8192,
               "Refuse frames larger than this after resizing");
  return table;
}

Expected<Video> ImportVideo(const std::filesystem::path& path, const ImportParams& params,
                            const Progress& progress) {
  if (path.empty()) {
    return MakeError(ErrorCode::kInvalidParams,
                     "video.import_path is empty; give the file with `swan run --video FILE` or "
                     "--video.import-path=FILE");
  }
  media::VideoReadLimits limits;
  auto decoded = media::ReadVideoFile(path, limits, progress.Sub(0.0, 0.8));
  if (!decoded) return tl::unexpected<Error>(decoded.error());
  const double source_fps = decoded->Fps();
  const double fps = params.fps > 0 ? params.fps : source_fps;
  const double end_s =
      params.duration_s > 0 ? params.start_s + params.duration_s : decoded->DurationS();
  if (params.start_s >= decoded->DurationS()) {
    return MakeError(ErrorCode::kInvalidParams,
                     "video.import_start_s = " + std::to_string(params.start_s) + " is past the end of '" +
                         path.string() + "' (" + std::to_string(decoded->DurationS()) + " s long)");
  }
  const int frames = static_cast<int>(std::floor((std::min(end_s, decoded->DurationS()) -
                                                  params.start_s) * fps + 1e-9));
  if (frames < 1) {
    return MakeError(ErrorCode::kInvalidParams, "the trimmed clip of '" + path.string() +
                                                    "' has no frames; lengthen video.import_duration_s");
  }
  if (frames > params.max_frames) {
    return MakeError(ErrorCode::kInvalidParams,
                     "'" + path.string() + "' gives " + std::to_string(frames) +
                         " frames, more than video.import_max_frames = " +
                         std::to_string(params.max_frames) +
                         "; trim it with --video.import-duration-s, lower --video.import-fps, or "
                         "raise the limit");
  }
  int width = decoded->Width();
  int height = decoded->Height();
  if (params.width > 0 || params.height > 0) {
    width = params.width > 0 ? params.width
                             : static_cast<int>(std::lround(1.0 * params.height * width / height));
    height = params.height > 0 ? params.height
                               : static_cast<int>(std::lround(1.0 * params.width * height / decoded->Width()));
  }
  if (std::max(width, height) > params.max_side_px) {
    return MakeError(ErrorCode::kInvalidParams,
                     "frames of '" + path.string() + "' are " + std::to_string(width) + "x" +
                         std::to_string(height) + ", larger than video.import_max_side_px = " +
                         std::to_string(params.max_side_px) + "; resize with --video.import-width");
  }
  Video out(width, height, fps);
  out.Reserve(frames);
  for (int i = 0; i < frames; ++i) {
    if (progress.IsCancelled()) return MakeError(ErrorCode::kCancelled, "cancelled by the user");
    // Nearest source frame to the output frame's time.
    const double t = params.start_s + i / fps;
    const int src = std::clamp(static_cast<int>(std::lround(t * source_fps)), 0,
                               decoded->FrameCount() - 1);
    cv::Mat frame = decoded->Frame(src);
    if (frame.cols != width || frame.rows != height) {
      cv::Mat resized;
      cv::resize(frame, resized, cv::Size(width, height), 0, 0, cv::INTER_AREA);
      frame = resized;
    }
    if (auto ok = out.AppendFrame(frame); !ok) return tl::unexpected<Error>(ok.error());
    progress.Sub(0.8, 1.0).Report(static_cast<double>(i + 1) / frames, "resampling");
  }
  return out;
}

}  // namespace swan::video
