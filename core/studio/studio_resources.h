// Locating the studio's data files (motion capture) at run time, independent of the working
// directory.
//
// A path relative to the studio folder (e.g. "mocap/01_01.bvh") is looked up as
// "studio/<path>" in the resource directories of core/common/resources.h, in their order.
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
