// Storage shared by Video and MaskSequence: a sequence of equally sized 8-bit images, one
// exact-size, continuous allocation per frame. Frames never move once stored, so a cv::Mat header
// obtained from Frame() stays valid (and keeps its frame alive, by reference count) however many
// frames are appended later. Internal to core/model.
#pragma once

#include <cstddef>
#include <opencv2/core/mat.hpp>
#include <vector>

#include "core/common/error.h"

namespace swan::internal {

class FrameStore {
 public:
  FrameStore() = default;
  // Frames will be `width` x `height` pixels of OpenCV type `type` (e.g. CV_8UC3).
  FrameStore(int width, int height, int type) : width_(width), height_(height), type_(type) {}

  [[nodiscard]] int Width() const { return width_; }
  [[nodiscard]] int Height() const { return height_; }
  [[nodiscard]] int Type() const { return type_; }
  [[nodiscard]] int Count() const { return static_cast<int>(frames_.size()); }
  // Pixel bytes of every frame plus the frame headers' bookkeeping.
  [[nodiscard]] std::size_t MemoryBytes() const;
  void Reserve(int frame_count) { frames_.reserve(static_cast<std::size_t>(frame_count)); }

  // kInvalidArgument (naming `what`, e.g. "video frame") if `frame` is not width x height of the
  // store's type.
  [[nodiscard]] Expected<void> CheckFrame(const cv::Mat& frame, const char* what) const;
  // Stores `frame` without copying if it is continuous and not shared with a ROI parent;
  // otherwise stores an exact-size copy. The caller must have checked it with CheckFrame.
  void Adopt(cv::Mat frame);

  // A header into the stored frame; 0 <= i < Count().
  [[nodiscard]] const cv::Mat& Frame(int i) const;
  [[nodiscard]] const std::vector<cv::Mat>& Frames() const { return frames_; }

 private:
  int width_ = 0;
  int height_ = 0;
  int type_ = 0;
  std::vector<cv::Mat> frames_;
};

}  // namespace swan::internal
