#include "core/studio/studio_resources.h"

#include <unistd.h>

#include <array>
#include <cstdlib>
#include <string>
#include <system_error>

namespace swan::studio {
namespace {

// Set by core/studio/CMakeLists.txt for this file only.
#ifndef SWAN_SOURCE_RESOURCE_DIR
#define SWAN_SOURCE_RESOURCE_DIR ""
#endif
#ifndef SWAN_INSTALL_RESOURCE_DIR
#define SWAN_INSTALL_RESOURCE_DIR ""
#endif

std::filesystem::path ExecutableDir() {
  std::array<char, 4096> buffer{};
  const ssize_t length = ::readlink("/proc/self/exe", buffer.data(), buffer.size() - 1);
  if (length <= 0) return {};
  return std::filesystem::path(std::string(buffer.data(), static_cast<std::size_t>(length)))
      .parent_path();
}

}  // namespace

std::vector<std::filesystem::path> StudioResourceDirs() {
  std::vector<std::filesystem::path> dirs;
  if (const char* env = std::getenv("SWAN_RESOURCE_DIR"); env != nullptr && *env != '\0') {
    dirs.push_back(std::filesystem::path(env) / "studio");
  }
  if (const std::string source = SWAN_SOURCE_RESOURCE_DIR; !source.empty()) {
    dirs.push_back(std::filesystem::path(source) / "studio");
  }
  if (const auto exe = ExecutableDir(); !exe.empty()) {
    dirs.push_back(exe.parent_path() / "share" / "swan-studio" / "resources" / "studio");
  }
  if (const std::string install = SWAN_INSTALL_RESOURCE_DIR; !install.empty()) {
    dirs.push_back(std::filesystem::path(install) / "studio");
  }
  return dirs;
}

Expected<std::filesystem::path> FindStudioResource(const std::filesystem::path& relative) {
  std::error_code ec;
  if (relative.is_absolute()) {
    if (std::filesystem::is_regular_file(relative, ec)) return relative;
    return MakeError(ErrorCode::kNotFound,
                     "studio resource " + relative.string() + " does not exist");
  }
  std::string searched;
  for (const auto& dir : StudioResourceDirs()) {
    const auto candidate = dir / relative;
    if (std::filesystem::is_regular_file(candidate, ec)) return candidate;
    searched += (searched.empty() ? "" : ", ") + dir.string();
  }
  return MakeError(ErrorCode::kNotFound,
                   "studio resource '" + relative.string() +
                       "' was not found in any of: " + searched +
                       "; set SWAN_RESOURCE_DIR to the folder that holds studio/ (the source "
                       "tree's resources/ or the installed share/swan-studio/resources)");
}

}  // namespace swan::studio
