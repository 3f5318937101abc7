// Writes 8-bit BGR frames (cv::Mat CV_8UC3) to a video file with FFmpeg: H.264 (libx264) in
// yuv420p when this FFmpeg has it, else MPEG-4 Part 2 (with a note saying so). The container
// follows the file name's extension (.mp4, .mov, .mkv, ...); MP4 and MOV files are written with
// the index at the front ("faststart") so players and browsers can stream them.
//
// Crash safety: frames go to a temporary file beside the destination (".<name>.tmp-<pid>-<n>")
// that Close() renames over it, so a crash or an abandoned writer never leaves a half-written
// video under the destination's name.
//
// Colour: BT.601 limited range, as FFmpeg's scaler converts by default and as ReadVideoFile reads
// it back. yuv420p needs even sides: an odd width or height is padded by one column or row that
// repeats the image's last one.
//
// FFmpeg's own log output is silenced (av_log_set_level(AV_LOG_QUIET), process-wide): libraries
// do not print; every failure comes back as an Error instead.
#pragma once

#include <filesystem>
#include <memory>
#include <opencv2/core/mat.hpp>
#include <string>
#include <string_view>

#include "core/common/error.h"

namespace swan::media {

struct VideoWriterOptions {
  // libx264 constant rate factor, in [0, 51]: 0 lossless, 18 visually transparent, 23 x264's
  // default. The MPEG-4 fallback maps it to a fixed quantiser in [1, 31].
  int crf = 18;
  // libx264 speed preset: ultrafast, superfast, veryfast, faster, fast, medium, slow, slower,
  // veryslow. Ignored by the fallback.
  std::string preset = "veryfast";

  // kInvalidParams naming the field for a crf outside [0, 51] or an unknown preset.
  [[nodiscard]] Expected<void> Validate() const;
};

class VideoWriter {
 public:
  VideoWriter();
  // An open writer is abandoned: the temporary file is removed and the destination untouched.
  ~VideoWriter();
  VideoWriter(VideoWriter&& other) noexcept;
  VideoWriter& operator=(VideoWriter&& other) noexcept;
  VideoWriter(const VideoWriter&) = delete;
  VideoWriter& operator=(const VideoWriter&) = delete;

  // Starts a `width` x `height` video (each side in [1, 16384]) at `fps` frames per second (in
  // (0, 1000]) that Close() will place at `path`, creating missing parent directories.
  // kInvalidArgument for bad sizes, rates or an extension FFmpeg has no container for;
  // kInvalidParams for bad options; kUnavailable when FFmpeg has neither encoder; kIo when the
  // file cannot be created. Calling Open on an open writer abandons the previous video first.
  Expected<void> Open(const std::filesystem::path& path, int width, int height, double fps,
                      const VideoWriterOptions& options = {});

  // Appends one frame (CV_8UC3, exactly the size given to Open). kInvalidArgument for the wrong
  // type or size or a writer that is not open; kIo when encoding or writing fails (the writer
  // is then abandoned).
  Expected<void> Write(const cv::Mat& bgr);

  // Flushes the encoder, finishes the file and renames it to the destination. kInvalidArgument
  // if not open; kIo on failure (the temporary file is removed, the destination untouched). A
  // video with zero frames is an error (kInvalidArgument): there is nothing to play.
  Expected<void> Close();

  // Drops the video being written without touching the destination.
  void Abandon();

  [[nodiscard]] bool IsOpen() const;
  [[nodiscard]] int FramesWritten() const;
  // The encoder in use ("libx264" or "mpeg4"); empty when not open.
  [[nodiscard]] std::string_view EncoderName() const;
  // Why the encoder is not H.264 (empty when it is, or when not open), e.g. "libx264 is not
  // available in this FFmpeg build; the video is MPEG-4 Part 2 instead".
  [[nodiscard]] std::string Note() const;

 private:
  struct State;
  std::unique_ptr<State> state_;
};

}  // namespace swan::media
