// Locating the studio's data files (motion capture) at run time, independent of the working
// directory.
//
// Lookup order for a path relative to the studio folder (e.g. "mocap/01_01.bvh"); the first
// directory that contains the file wins:
//   1. $SWAN_RESOURCE_DIR/studio, when the environment variable is set and non-empty (for
//      relocated installs and tests);
//   2. <source tree>/resources/studio, compiled in for builds from a source checkout;
//   3. <directory of the running executable>/../share/swan-studio/resources/studio (an installed
//      or relocated package);
//   4. <install prefix>/share/swan-studio/resources/studio, the configured install location.
#pragma once

#include <filesystem>
#include <string_view>
#include <vector>

#include "core/common/error.h"

namespace swan::studio {

// The candidate studio resource directories in lookup order (they need not exist).
[[nodiscard]] std::vector<std::filesystem::path> StudioResourceDirs();

// The path of the studio resource `relative` (a relative path; an absolute path is returned as
// is when the file exists). kNotFound, listing every directory searched, when no candidate holds
// the file.
[[nodiscard]] Expected<std::filesystem::path> FindStudioResource(
    const std::filesystem::path& relative);

}  // namespace swan::studio
