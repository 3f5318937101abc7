// Locating the data files under resources/ (workflows, mocap, presets, shaders) at run time,
// independent of the working directory.
//
// Lookup order for a path relative to the resources folder (e.g. "comfyui/workflows.json"); the
// first directory that holds the file wins:
//   1. $SWAN_RESOURCE_DIR, when set and non-empty (relocated installs, tests);
//   2. <source tree>/resources, compiled in for builds from a source checkout;
//   3. <directory of the running executable>/../share/swan-studio/resources (a relocated package);
//   4. <install prefix>/share/swan-studio/resources, the configured install location.
#pragma once

#include <filesystem>
#include <vector>

#include "core/common/error.h"

namespace swan {

// The candidate resource directories in lookup order (they need not exist).
[[nodiscard]] std::vector<std::filesystem::path> ResourceDirs();

// The path of resource `relative`. kNotFound, listing every directory searched, when none holds
// it.
[[nodiscard]] Expected<std::filesystem::path> FindResource(const std::filesystem::path& relative);

}  // namespace swan
