// Synthetic clips for the tracker tests, drawn with OpenCV (core tests have no GL): a textured
// ellipse ("blob") moving rigidly over a flat background, with its exact masks and motion.
#pragma once

#include <Eigen/Core>
#include <cstdint>

#include "core/model/mask_sequence.h"
#include "core/model/video.h"

namespace swan::track::testing {

struct BlobClipSpec {
  int width = 160;
  int height = 120;
  int frames = 16;
  double fps = 16.0;
  Eigen::Vector2f start_centre{60.0F, 60.0F};  // pixels, frame 0
  Eigen::Vector2f velocity{1.5F, 0.5F};        // pixels per frame
  Eigen::Vector2f radii{40.0F, 28.0F};         // ellipse semi-axes, pixels
  // Semi-axes grow by this factor per frame (1: rigid).
  float growth_per_frame = 1.0F;
  std::uint64_t seed = 7;
};

struct BlobClip {
  Video video;
  MaskSequence masks;
};

// The blob shows a fixed random texture that moves with it (texture point q appears at
// q + f * velocity in frame f); the background is flat grey.
BlobClip MakeBlobClip(const BlobClipSpec& spec);

}  // namespace swan::track::testing
