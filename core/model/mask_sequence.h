// Per-frame binary segmentation masks of a Video: one CV_8UC1 image per frame, the same size as
// the video, with 255 on the subject and 0 elsewhere. Storage as in Video (one exact-size
// allocation per frame; Frame(i) is a header into it, not a copy).
#pragma once

#include <cstddef>
#include <filesystem>
#include <opencv2/core/mat.hpp>

#include "core/common/error.h"
#include "core/common/progress.h"
#include "core/model/frame_store.h"

namespace swan {

class MaskSequence {
 public:
  // An empty 0x0 sequence.
  MaskSequence() = default;
  // An empty sequence of `width` x `height` masks (both > 0).
  MaskSequence(int width, int height);

  [[nodiscard]] int Width() const { return store_.Width(); }
  [[nodiscard]] int Height() const { return store_.Height(); }
  [[nodiscard]] int FrameCount() const { return store_.Count(); }
  [[nodiscard]] std::size_t MemoryBytes() const { return store_.MemoryBytes(); }
  void Reserve(int frame_count) { store_.Reserve(frame_count); }

  // Appends a binarised copy of `mask`: pixels > 127 become 255, the others 0. kInvalidArgument
  // (and no change) unless it is Width() x Height() of type CV_8UC1.
  Expected<void> AppendMask(const cv::Mat& mask);

  // A header into mask i (0 <= i < FrameCount()); values are 0 or 255 unless the caller wrote
  // other values through a header.
  [[nodiscard]] cv::Mat Frame(int i) const { return store_.Frame(i); }
  // The number of non-zero pixels of mask i.
  [[nodiscard]] int Area(int i) const;

 private:
  internal::FrameStore store_;
};

// Writes `dir`/masks.json {format: "swan-masks", version: 1, width, height, frame_count} and
// `dir`/masks/000000.png, ... (8-bit grayscale), in parallel, metadata last. kIo, kCancelled.
Expected<void> SaveMaskSequence(const MaskSequence& masks, const std::filesystem::path& dir,
                                const Progress& progress = {});

// Reads an artifact written by SaveMaskSequence; PNGs are read as grayscale and thresholded at
// 127. kNotFound if `dir`, masks.json or a mask is missing; kCorruptData naming the file for
// malformed metadata, an undecodable mask or a mask of the wrong size; kCancelled.
Expected<MaskSequence> LoadMaskSequence(const std::filesystem::path& dir,
                                        const Progress& progress = {});

}  // namespace swan
