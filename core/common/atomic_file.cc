#include "core/common/atomic_file.h"

#include <fcntl.h>
#include <unistd.h>

#include <atomic>
#include <cerrno>
#include <cstdio>
#include <cstring>
#include <fstream>
#include <sstream>
#include <string>

namespace swan {
namespace fs = std::filesystem;
namespace {

std::string Errno() { return std::strerror(errno); }

fs::path TempPathFor(const fs::path& path) {
  static std::atomic<unsigned> counter{0};
  return path.parent_path() / ("." + path.filename().string() + ".tmp-" +
                               std::to_string(::getpid()) + "-" + std::to_string(counter++));
}

Expected<void> CreateParentDirectories(const fs::path& path) {
  if (!path.has_parent_path()) return {};
  std::error_code ec;
  fs::create_directories(path.parent_path(), ec);
  if (ec) {
    return MakeError(ErrorCode::kIo, "cannot create directory '" + path.parent_path().string() +
                                         "': " + ec.message());
  }
  return {};
}

}  // namespace

Expected<void> SyncDirectory(const fs::path& dir) {
  const int fd = ::open(dir.empty() ? "." : dir.c_str(), O_RDONLY | O_DIRECTORY);
  if (fd < 0)
    return MakeError(ErrorCode::kIo, "cannot open directory '" + dir.string() + "': " + Errno());
  const int rc = ::fsync(fd);
  ::close(fd);
  if (rc != 0)
    return MakeError(ErrorCode::kIo, "cannot sync directory '" + dir.string() + "': " + Errno());
  return {};
}

Expected<void> WriteFileAtomicWith(const fs::path& path,
                                   const std::function<Expected<void>(std::FILE*)>& write) {
  std::error_code ec;
  if (auto made = CreateParentDirectories(path); !made) return made;
  const fs::path tmp = TempPathFor(path);
  std::FILE* file = std::fopen(tmp.c_str(), "wb");
  if (!file) return MakeError(ErrorCode::kIo, "cannot create '" + tmp.string() + "': " + Errno());

  auto abandon = [&](Error error) -> Expected<void> {
    std::fclose(file);
    fs::remove(tmp, ec);
    return tl::unexpected<Error>(std::move(error));
  };
  if (auto written = write(file); !written) return abandon(written.error());
  if (std::fflush(file) != 0 || ::fsync(::fileno(file)) != 0) {
    return abandon(Error{ErrorCode::kIo, "cannot write '" + path.string() + "': " + Errno()});
  }
  if (std::fclose(file) != 0) {
    fs::remove(tmp, ec);
    return MakeError(ErrorCode::kIo, "cannot close '" + path.string() + "': " + Errno());
  }
  if (std::rename(tmp.c_str(), path.c_str()) != 0) {
    const std::string why = Errno();
    fs::remove(tmp, ec);
    return MakeError(ErrorCode::kIo,
                     "cannot move the new '" + path.string() + "' into place: " + why);
  }
  return SyncDirectory(path.parent_path());
}

Expected<void> WriteStagedFile(const fs::path& path, std::string_view text) {
  std::error_code ec;
  if (auto made = CreateParentDirectories(path); !made) return made;
  std::FILE* file = std::fopen(path.c_str(), "wb");
  if (!file) return MakeError(ErrorCode::kIo, "cannot create '" + path.string() + "': " + Errno());
  const bool written =
      text.empty() || std::fwrite(text.data(), 1, text.size(), file) == text.size();
  const std::string why = written ? std::string() : Errno();
  if (std::fclose(file) != 0 || !written) {
    const std::string reason = written ? Errno() : why;
    fs::remove(path, ec);
    return MakeError(ErrorCode::kIo, "cannot write '" + path.string() + "': " + reason);
  }
  return {};
}

Expected<void> WriteFileAtomic(const fs::path& path, std::span<const std::byte> bytes) {
  return WriteFileAtomicWith(path, [&](std::FILE* f) -> Expected<void> {
    if (!bytes.empty() && std::fwrite(bytes.data(), 1, bytes.size(), f) != bytes.size()) {
      return MakeError(ErrorCode::kIo, "cannot write '" + path.string() + "': " + Errno());
    }
    return {};
  });
}

Expected<void> WriteFileAtomic(const fs::path& path, std::string_view text) {
  return WriteFileAtomic(path, std::as_bytes(std::span(text.data(), text.size())));
}

Expected<std::string> ReadFileToString(const fs::path& path) {
  std::error_code ec;
  if (!fs::exists(path, ec)) {
    return MakeError(ErrorCode::kNotFound, "file '" + path.string() + "' does not exist");
  }
  std::ifstream in(path, std::ios::binary);
  if (!in) return MakeError(ErrorCode::kIo, "cannot open '" + path.string() + "' for reading");
  std::ostringstream out;
  out << in.rdbuf();
  if (in.bad()) return MakeError(ErrorCode::kIo, "error while reading '" + path.string() + "'");
  return out.str();
}

}  // namespace swan
