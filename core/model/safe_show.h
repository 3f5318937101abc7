// The safety filter's output: the flyable show. Each drone's path is the trajectory that will be
// exported and flown (the polynomials the SafetyCertificate is computed on), sampled by the
// vehicles' controllers at control_rate_hz.
#pragma once

#include <filesystem>

#include "core/common/error.h"
#include "core/common/progress.h"
#include "core/model/show.h"

namespace swan {

struct SafeShow {
  Show show;
  // The rate of the filter's control steps (the MPC rate, e.g. 8 Hz for the Crazyflie model).
  double control_rate_hz = 0.0;

  // kInvalidArgument: an invalid show or a control rate that is not positive and finite.
  [[nodiscard]] Expected<void> Validate() const;
};

// Writes the show layout of show_io.h with format "swan-safe-show" and the extra show.json field
// control_rate_hz. kInvalidArgument if `safe` fails Validate(); kIo; kCancelled.
Expected<void> SaveSafeShow(const SafeShow& safe, const std::filesystem::path& dir,
                            const Progress& progress = {});

// Reads and validates an artifact written by SaveSafeShow. kNotFound if `dir` or a file is
// missing; kCorruptData naming the file and the fault; kCancelled.
Expected<SafeShow> LoadSafeShow(const std::filesystem::path& dir, const Progress& progress = {});

}  // namespace swan
