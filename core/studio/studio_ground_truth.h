// Ground truth of a studio clip, written beside the video so later stages can be scored exactly:
// the subject's mask per frame, a per-pixel surface-coordinate map (which material point of which
// part each pixel shows), the camera of every frame and the part names.
//
// Surface maps in memory: one CV_16UC3 image per frame, the video's size, with channel 0 = part
// id (0 where no subject part is visible), channel 1 = round(u * 65535) and channel 2 =
// round(v * 65535) for the surface coordinates (u, v) in [0, 1] of studio_geometry.h; all zero off
// the subject. A pixel's value is the surface seen through the pixel's centre.
//
// On disk (SaveStudioGroundTruth), in `dir`:
//   ground_truth.json  {format: "swan-studio-truth", version: 1, width, height, frame_count, fps,
//                       surface_maps: bool, parts: [{id, name}],
//                       cameras: [{eye: [x,y,z], target: [...], up: [...], vertical_fov_deg,
//                                  near_m, far_m}, ...]} (world metres, DESIGN.md section 5)
//   masks.json, masks/000000.png ...   SaveMaskSequence's layout (8-bit, 0 or 255)
//   surface/000000.png ...             16-bit 3-channel PNGs; as read by any image library in RGB
//                                      order, R = part id, G = u * 65535, B = v * 65535 (numpy:
//                                      imageio.imread(...) gives [..., 0] = part)
// The JSON is written last, so a directory without it is incomplete.
#pragma once

#include <Eigen/Core>
#include <filesystem>
#include <opencv2/core/mat.hpp>
#include <vector>

#include "core/common/error.h"
#include "core/common/progress.h"
#include "core/model/mask_sequence.h"
#include "core/model/video.h"
#include "core/studio/studio_geometry.h"
#include "core/studio/studio_scene.h"

namespace swan::studio {

// Quantisation of u and v in surface maps (levels for 1.0).
inline constexpr int kSurfaceCoordinateScale = 65535;

// One pixel of a surface map, decoded.
struct SurfaceSample {
  int part = 0;  // 0: no subject part
  float u = 0.0F;
  float v = 0.0F;
};

[[nodiscard]] SurfaceSample DecodeSurfacePixel(const cv::Vec3w& pixel);
[[nodiscard]] cv::Vec3w EncodeSurfacePixel(const SurfaceSample& sample);

struct StudioGroundTruth {
  int width = 0;
  int height = 0;
  double fps = 0.0;
  MaskSequence masks;
  std::vector<cv::Mat> surface;       // CV_16UC3 per frame; empty when not rendered
  std::vector<StudioCamera> cameras;  // one per frame
  std::vector<StudioPart> parts;

  [[nodiscard]] int FrameCount() const { return masks.FrameCount(); }
};

// A rendered clip: the video and its ground truth (same size, frame count and rate).
struct StudioClip {
  Video video;
  StudioGroundTruth truth;
};

// Writes `truth` to `dir` (created if needed) in the layout above, frames in parallel, the JSON
// last. kInvalidArgument if the frame counts or sizes disagree; kIo; kCancelled.
[[nodiscard]] Expected<void> SaveStudioGroundTruth(const StudioGroundTruth& truth,
                                                   const std::filesystem::path& dir,
                                                   const Progress& progress = {});

// Reads what SaveStudioGroundTruth wrote. kNotFound if `dir`, the JSON, the masks or a surface
// map is missing; kCorruptData naming the file for malformed JSON, an image of the wrong size or
// type, or counts that disagree; kCancelled.
[[nodiscard]] Expected<StudioGroundTruth> LoadStudioGroundTruth(const std::filesystem::path& dir,
                                                                const Progress& progress = {});

// The clip as `dir`/video (SaveVideo) and `dir`/ground_truth (SaveStudioGroundTruth).
[[nodiscard]] Expected<void> SaveStudioClip(const StudioClip& clip,
                                            const std::filesystem::path& dir,
                                            const Progress& progress = {});
[[nodiscard]] Expected<StudioClip> LoadStudioClip(const std::filesystem::path& dir,
                                                  const Progress& progress = {});

}  // namespace swan::studio
