// A video clip in memory: 8-bit BGR frames (OpenCV's CV_8UC3 layout) at a constant frame rate.
//
// Memory: a 121-frame 1280x720 clip is 335 MB of pixels, so each frame is one exact-size,
// continuous allocation and nothing else is held per frame (MemoryBytes() is the pixel bytes plus
// a few dozen bytes of header per frame). Frames never move once appended: a header returned by
// Frame(i) stays valid while the Video (or the header itself, by reference count) lives.
//
// Time: frame i shows the scene at time i / Fps() seconds; the clip lasts FrameCount() / Fps().
#pragma once

#include <cstddef>
#include <filesystem>
#include <opencv2/core/mat.hpp>

#include "core/common/error.h"
#include "core/common/progress.h"
#include "core/model/frame_store.h"

namespace swan {

class Video {
 public:
  // An empty 0x0 clip with no frames.
  Video() = default;
  // An empty clip whose frames will be `width` x `height` pixels, played at `fps` frames per
  // second (width, height > 0; fps > 0 and finite: LoadVideo and the video stages check this).
  Video(int width, int height, double fps);

  [[nodiscard]] int Width() const { return store_.Width(); }
  [[nodiscard]] int Height() const { return store_.Height(); }
  [[nodiscard]] int FrameCount() const { return store_.Count(); }
  [[nodiscard]] double Fps() const { return fps_; }
  // FrameCount() / Fps(); 0 for an empty clip.
  [[nodiscard]] double DurationS() const;
  // Bytes held: FrameCount() * Width() * Height() * 3 plus per-frame header bookkeeping.
  [[nodiscard]] std::size_t MemoryBytes() const { return store_.MemoryBytes(); }

  // Reserves bookkeeping for `frame_count` frames (pixels are allocated per frame on append).
  void Reserve(int frame_count) { store_.Reserve(frame_count); }
  // Appends a copy of `bgr`. kInvalidArgument (and no change) unless it is Width() x Height() of
  // type CV_8UC3.
  Expected<void> AppendFrame(const cv::Mat& bgr);
  // Appends `bgr`, taking over its buffer without a copy when it is continuous and owns exactly
  // this frame (as cv::Mat::create and cv::imdecode produce); other headers that share that buffer
  // then alias the video's frame. Same checks as the copying overload.
  Expected<void> AppendFrame(cv::Mat&& bgr);

  // A header into frame i's storage (0 <= i < FrameCount()), not a copy: writing through it
  // changes the video.
  [[nodiscard]] cv::Mat Frame(int i) const { return store_.Frame(i); }

 private:
  internal::FrameStore store_;
  double fps_ = 0.0;
};

// Writes `dir`/video.json {format: "swan-video", version: 1, width, height, fps, frame_count}
// and `dir`/frames/000000.png, ... (lossless, 8-bit BGR), creating `dir` if needed. Frames are
// encoded in parallel; the metadata is written last. Errors: kIo, kCancelled.
Expected<void> SaveVideo(const Video& video, const std::filesystem::path& dir,
                         const Progress& progress = {});

// Reads an artifact written by SaveVideo (frames decoded in parallel; other PNG flavours are
// converted to 8-bit BGR). kNotFound if `dir`, video.json or a frame is missing; kCorruptData
// naming the file for malformed metadata, an undecodable frame or a frame of the wrong size;
// kCancelled.
Expected<Video> LoadVideo(const std::filesystem::path& dir, const Progress& progress = {});

}  // namespace swan
