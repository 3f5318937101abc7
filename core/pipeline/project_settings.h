// Project-wide settings (the "project" parameter group): what every stage may read.
#pragma once

#include <cstdint>
#include <string>

#include "core/common/params.h"

namespace swan::pipeline {

// The prompt the quick start runs when the user gives none (one of the paper's Figure 2 shows).
inline constexpr const char* kDefaultPrompt =
    "A humpback whale breaching out of calm water, rolling, and falling back.";

struct ProjectSettings {
  std::string prompt = kDefaultPrompt;
  // Seeds every random choice in every stage (reference video, sampling, ...).
  std::int64_t seed = 1;
  // N of the paper: the number of drones the show is designed for.
  int drones = 500;
};

const ParamTable<ProjectSettings>& ProjectSettingsTable();

}  // namespace swan::pipeline
