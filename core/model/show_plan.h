// The planner's output: the unconstrained show. Each drone's path is its C^2 reference trajectory
// Gamma_k (the paper's planning stage: smoothed, scaled tracks assigned to drones by min-cost flow,
// with takeoff, transitions and landing), with its phases and LED track. It has not been through
// the safety filter: the preview draws it, nothing flies it.
#pragma once

#include <Eigen/Core>
#include <filesystem>

#include "core/common/error.h"
#include "core/common/progress.h"
#include "core/model/show.h"

namespace swan {

struct ShowPlan {
  Show show;
  // The scale from video pixels to world metres.
  double metres_per_pixel = 0.0;
  // Maps a video pixel (u_px right, v_px down, 1) to its world point in metres (z up, in the
  // show plane of DESIGN.md §5): world = image_to_world * (u, v, 1)^T. An affine map, not a
  // projective one: the result is the point itself, not homogeneous.
  Eigen::Matrix3d image_to_world = Eigen::Matrix3d::Identity();
  // How many drones beyond the requested fleet the formation needed (0 if the fleet sufficed).
  int required_extra_drones = 0;

  // kInvalidArgument: an invalid show, a scale that is not positive and finite, a non-finite
  // matrix, or a negative extra-drone count.
  [[nodiscard]] Expected<void> Validate() const;
};

// Writes the show layout of show_io.h with format "swan-show-plan" and the extra show.json
// fields metres_per_pixel, image_to_world (3 rows of 3) and required_extra_drones.
// kInvalidArgument if `plan` fails Validate(); kIo; kCancelled.
Expected<void> SaveShowPlan(const ShowPlan& plan, const std::filesystem::path& dir,
                            const Progress& progress = {});

// Reads and validates an artifact written by SaveShowPlan. kNotFound if `dir` or a file is
// missing; kCorruptData naming the file and the fault; kCancelled.
Expected<ShowPlan> LoadShowPlan(const std::filesystem::path& dir, const Progress& progress = {});

}  // namespace swan
