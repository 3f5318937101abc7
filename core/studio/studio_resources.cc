#include "core/studio/studio_resources.h"

#include "core/common/resources.h"

namespace swan::studio {

std::vector<std::filesystem::path> StudioResourceDirs() {
  std::vector<std::filesystem::path> dirs = ResourceDirs();
  for (auto& dir : dirs) dir /= "studio";
  return dirs;
}

Expected<std::filesystem::path> FindStudioResource(const std::filesystem::path& relative) {
  if (relative.is_absolute()) {
    std::error_code ec;
    if (std::filesystem::is_regular_file(relative, ec)) return relative;
    return MakeError(ErrorCode::kNotFound,
                     "studio resource " + relative.string() + " does not exist");
  }
  return FindResource(std::filesystem::path("studio") / relative);
}

}  // namespace swan::studio
