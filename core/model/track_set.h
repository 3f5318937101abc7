// The tracker's output: the set S of trajectory segments of the paper's Algorithm 1. Each
// segment follows one point of the subject through consecutive video frames, with the colour the
// point has in each frame; segments start and end as points appear and disappear, and a logical
// drone slot may be carried by several segments over time.
//
// Image coordinates in pixels: x to the right, y down, (0, 0) the top-left corner of the top-left
// pixel. Frame f is the video frame at time f / fps seconds.
#pragma once

#include <Eigen/Core>
#include <array>
#include <cstdint>
#include <filesystem>
#include <vector>

#include "core/common/error.h"
#include "core/common/progress.h"

namespace swan {

struct TrackSegment {
  // Logical drone slot that carries this segment, or -1 when none is assigned.
  int slot = -1;
  // The first video frame the segment covers.
  int start_frame = 0;
  // One position per frame from start_frame on, in pixels.
  std::vector<Eigen::Vector2f> positions_px;
  // One RGB colour per frame, the same length as positions_px.
  std::vector<std::array<std::uint8_t, 3>> colours_rgb;

  [[nodiscard]] int Length() const { return static_cast<int>(positions_px.size()); }
  // One past the last frame covered.
  [[nodiscard]] int EndFrame() const { return start_frame + Length(); }
  [[nodiscard]] bool IsActive(int frame) const {
    return frame >= start_frame && frame < EndFrame();
  }
};

struct TrackSet {
  int width = 0;   // of the tracked video, pixels
  int height = 0;  // of the tracked video, pixels
  double fps = 0.0;
  int frame_count = 0;
  std::vector<TrackSegment> segments;

  // The number of segments covering `frame`.
  [[nodiscard]] int ActiveCount(int frame) const;
  // One past the last frame any segment covers; 0 without segments.
  [[nodiscard]] int EndFrame() const;
  // The total number of per-frame points, the sum of the segment lengths.
  [[nodiscard]] std::int64_t PointCount() const;

  // kInvalidArgument naming the first fault: width, height or fps not positive (fps also finite),
  // frame_count negative, a segment with no positions, colours of a different length, a slot
  // below -1, a non-finite position, or a segment outside frames [0, frame_count).
  [[nodiscard]] Expected<void> Validate() const;
};

// Writes `dir`/tracks.json {format: "swan-tracks", version: 1, width, height, fps, frame_count,
// segment_count, point_count} and the arrays (S segments, P = sum of lengths, segments
// concatenated in order): segment_slot.npy int32 (S), segment_start.npy int32 (S),
// segment_length.npy int32 (S), positions.npy float32 (P, 2), colours.npy uint8 (P, 3).
// kInvalidArgument if `tracks` fails Validate(); kIo, kCancelled.
Expected<void> SaveTrackSet(const TrackSet& tracks, const std::filesystem::path& dir,
                            const Progress& progress = {});

// Reads and validates an artifact written by SaveTrackSet. kNotFound if `dir` or a file is
// missing; kCorruptData naming the file for malformed metadata, an array of the wrong dtype or
// shape, counts that disagree with tracks.json, or content that fails TrackSet::Validate();
// kCancelled.
Expected<TrackSet> LoadTrackSet(const std::filesystem::path& dir, const Progress& progress = {});

}  // namespace swan
