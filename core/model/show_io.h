// The on-disk layout shared by the Show-based artifacts (ShowPlan, SafeShow). Internal to
// core/model.
//
// `dir`/show.json: {format, version: 1, drone_count, duration_s, vehicle_preset, plane, degree,
// piece_count, led_keyframe_count, phase_count} plus the artifact's own fields. Per-drone data is
// stored CSR-style: drone d's entries of a concatenated array are [offsets[d], offsets[d + 1]).
//   breakpoints.npy        float64 (piece_count + D)   every drone's breakpoints, in drone order
//   breakpoint_offsets.npy int64   (D + 1)
//   coefficients.npy       float64 (piece_count, 3, degree + 1)
//   led_times.npy          float64 (K)                 K = led_keyframe_count
//   led_colours.npy        uint8   (K, 3)              RGB
//   led_offsets.npy        int64   (D + 1)
//   phases.npy             float64 (Q, 2)              [begin_s, end_s), Q = phase_count
//   phase_kinds.npy        uint8   (Q)                 FlightPhase values
//   phase_offsets.npy      int64   (D + 1)
//   pads.npy               float64 (D, 3)              metres
#pragma once

#include <filesystem>
#include <nlohmann/json.hpp>
#include <string_view>

#include "core/common/error.h"
#include "core/common/progress.h"
#include "core/model/show.h"

namespace swan::internal {

// Writes `show` with `extra` merged into show.json (show.json last). kInvalidArgument if the show
// fails Validate(); kIo; kCancelled.
Expected<void> SaveShowArtifact(const Show& show, const std::filesystem::path& dir,
                                std::string_view format, const nlohmann::json& extra,
                                const Progress& progress);

struct LoadedShow {
  Show show;
  nlohmann::json meta;              // the whole show.json, for the artifact's own fields
  std::filesystem::path meta_file;  // its path, for error messages
};

// Reads and validates the layout above, requiring show.json's format to be `format`.
// kNotFound, kCorruptData naming the file, kCancelled.
Expected<LoadedShow> LoadShowArtifact(const std::filesystem::path& dir, std::string_view format,
                                      const Progress& progress);

}  // namespace swan::internal
