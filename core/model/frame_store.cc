#include "core/model/frame_store.h"

#include <cassert>
#include <string>

namespace swan::internal {

std::size_t FrameStore::MemoryBytes() const {
  std::size_t bytes = frames_.capacity() * sizeof(cv::Mat);
  for (const cv::Mat& frame : frames_) bytes += frame.total() * frame.elemSize();
  return bytes;
}

Expected<void> FrameStore::CheckFrame(const cv::Mat& frame, const char* what) const {
  if (frame.type() != type_ || frame.dims != 2) {
    return MakeError(ErrorCode::kInvalidArgument, std::string(what) + " has OpenCV type " +
                                                      std::to_string(frame.type()) + " but type " +
                                                      std::to_string(type_) + " is required");
  }
  if (frame.cols != width_ || frame.rows != height_) {
    return MakeError(ErrorCode::kInvalidArgument,
                     std::string(what) + " is " + std::to_string(frame.cols) + "x" +
                         std::to_string(frame.rows) + " pixels but the sequence is " +
                         std::to_string(width_) + "x" + std::to_string(height_));
  }
  return {};
}

void FrameStore::Adopt(cv::Mat frame) {
  assert(frame.type() == type_ && frame.cols == width_ && frame.rows == height_);
  // A submatrix keeps its whole parent allocation alive, and a non-continuous one wastes its
  // padding: only a buffer that is exactly this frame is kept as it is.
  const bool exact =
      frame.isContinuous() && frame.u != nullptr && frame.datastart == frame.data &&
      static_cast<std::size_t>(frame.dataend - frame.datastart) == frame.total() * frame.elemSize();
  frames_.push_back(exact ? std::move(frame) : frame.clone());
}

const cv::Mat& FrameStore::Frame(int i) const {
  assert(i >= 0 && i < Count());
  return frames_[static_cast<std::size_t>(i)];
}

}  // namespace swan::internal
