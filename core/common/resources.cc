#include "core/common/resources.h"

#include <unistd.h>

#include <cstdlib>

namespace swan {
namespace fs = std::filesystem;

std::vector<fs::path> ResourceDirs() {
  std::vector<fs::path> dirs;
  if (const char* env = std::getenv("SWAN_RESOURCE_DIR"); env && *env) dirs.emplace_back(env);
  dirs.emplace_back(SWAN_SOURCE_RESOURCE_DIR);
  std::error_code ec;
  const fs::path exe = fs::read_symlink("/proc/self/exe", ec);
  if (!ec) dirs.push_back(exe.parent_path().parent_path() / "share/swan-studio/resources");
  dirs.emplace_back(SWAN_INSTALL_RESOURCE_DIR);
  return dirs;
}

Expected<fs::path> FindResource(const fs::path& relative) {
  std::string searched;
  std::error_code ec;
  for (const auto& dir : ResourceDirs()) {
    const fs::path candidate = dir / relative;
    if (fs::is_regular_file(candidate, ec)) return candidate;
    searched += (searched.empty() ? "" : ", ") + dir.string();
  }
  return MakeError(ErrorCode::kNotFound,
                   "resource '" + relative.string() + "' was not found in any of: " + searched +
                       "; set SWAN_RESOURCE_DIR to the folder holding SWAN Studio's resources/");
}

}  // namespace swan
