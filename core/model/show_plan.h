// The planner's output: the unconstrained show. Each drone's path is its C^2 reference trajectory
// Gamma_k (the paper's planning stage: smoothed, scaled tracks assigned to drones by min-cost flow,
// with takeoff, transitions and landing), with its phases and LED track. It has not been through
// the safety filter: the preview draws it, nothing flies it.
#pragma once

#include <Eigen/Core>
#include <filesystem>
#include <vector>

#include "core/common/error.h"
#include "core/common/progress.h"
#include "core/model/show.h"

namespace swan {

// One knot of the formation's time map: at show time show_s the formation depicts video frame
// video_frame (fractional frames between knots; frame f is at video time f / fps).
struct TimeMapKnot {
  double show_s = 0.0;
  double video_frame = 0.0;
};

struct ShowPlan {
  Show show;
  // Which video frame the formation depicts at each show time: knots with increasing show_s and
  // increasing video_frame, linear between them, the end frames held outside (takeoff, landing).
  // Empty for plans saved before the map was stored (readers then map the formation phase
  // linearly).
  std::vector<TimeMapKnot> time_map;
  // The scale from video pixels to world metres.
  double metres_per_pixel = 0.0;
  // Maps a video pixel (u_px right, v_px down, 1) to its world point in metres (z up, in the
  // show plane of DESIGN.md §5): world = image_to_world * (u, v, 1)^T. An affine map, not a
  // projective one: the result is the point itself, not homogeneous.
  Eigen::Matrix3d image_to_world = Eigen::Matrix3d::Identity();
  // How many drones beyond the requested fleet the formation needed (0 if the fleet sufficed).
  int required_extra_drones = 0;

  // The video frame the formation depicts at `show_s` (fractional); -1 without a time map.
  [[nodiscard]] double VideoFrameAt(double show_s) const;

  // kInvalidArgument: an invalid show, a scale that is not positive and finite, a non-finite
  // matrix, a negative extra-drone count, or a time map that is not finite and increasing.
  [[nodiscard]] Expected<void> Validate() const;
};

// Writes the show layout of show_io.h with format "swan-show-plan" and the extra show.json
// fields metres_per_pixel, image_to_world (3 rows of 3), required_extra_drones and time_map
// ({"show_s": [...], "video_frame": [...]}, omitted when empty).
// kInvalidArgument if `plan` fails Validate(); kIo; kCancelled.
Expected<void> SaveShowPlan(const ShowPlan& plan, const std::filesystem::path& dir,
                            const Progress& progress = {});

// The video frame `map` depicts at `show_s` (fractional; the end frames held outside); -1 for an
// empty map.
double TimeMapFrameAt(const std::vector<TimeMapKnot>& map, double show_s);

// The inverse: the show time at which `map` depicts `video_frame` (its first and last show times
// outside the map's frames); -1 for an empty map.
double TimeMapShowTimeOf(const std::vector<TimeMapKnot>& map, double video_frame);

// Only the time map of the plan artifact in `dir` (its show.json), without loading the show:
// empty for a plan saved before the map was stored. kNotFound, kCorruptData as LoadShowPlan.
Expected<std::vector<TimeMapKnot>> LoadTimeMap(const std::filesystem::path& dir);

// Reads and validates an artifact written by SaveShowPlan. kNotFound if `dir` or a file is
// missing; kCorruptData naming the file and the fault; kCancelled.
Expected<ShowPlan> LoadShowPlan(const std::filesystem::path& dir, const Progress& progress = {});

}  // namespace swan
