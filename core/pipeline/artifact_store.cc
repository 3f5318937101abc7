#include "core/pipeline/artifact_store.h"

#include <fcntl.h>
#include <signal.h>
#include <unistd.h>

#include <algorithm>
#include <atomic>
#include <cerrno>
#include <nlohmann/json.hpp>
#include <vector>

#include "core/common/atomic_file.h"
#include "core/common/hash.h"

namespace swan::pipeline {
namespace fs = std::filesystem;
namespace {

constexpr std::string_view kTempPrefix = ".tmp-";
constexpr std::string_view kTrashPrefix = ".trash-";
constexpr int kManifestVersion = 1;

std::string ContentHash(const std::vector<ArtifactFile>& files) {
  Hasher hasher;
  for (const auto& f : files) hasher.UpdateField(f.path).UpdateField(f.checksum);
  return hasher.HexDigest();
}

nlohmann::json ToJson(const ArtifactManifest& m) {
  nlohmann::json files = nlohmann::json::array();
  for (const auto& f : m.files) {
    files.push_back({{"path", f.path}, {"size_bytes", f.size_bytes}, {"checksum", f.checksum}});
  }
  return {{"format", "swan-artifact"},
          {"version", kManifestVersion},
          {"stage", m.stage},
          {"key", m.key},
          {"backend", m.backend},
          {"files", files},
          {"content_hash", m.content_hash},
          {"diagnostics", m.diagnostics},
          {"compute_seconds", m.compute_seconds}};
}

Expected<void> SyncFile(const fs::path& path) {
  const int fd = ::open(path.c_str(), O_RDONLY);
  if (fd < 0) return MakeError(ErrorCode::kIo, "cannot open '" + path.string() + "' to sync it");
  const int rc = ::fsync(fd);
  ::close(fd);
  if (rc != 0) return MakeError(ErrorCode::kIo, "cannot sync '" + path.string() + "' to disk");
  return {};
}

// Artifacts with more files than this are flushed with one syncfs instead of an fsync per file.
constexpr std::size_t kPerFileSyncLimit = 64;

Expected<void> SyncFileSystemOf(const fs::path& dir) {
  const int fd = ::open(dir.c_str(), O_RDONLY | O_DIRECTORY);
  if (fd < 0) return MakeError(ErrorCode::kIo, "cannot open '" + dir.string() + "' to sync it");
  const int rc = ::syncfs(fd);
  ::close(fd);
  if (rc != 0) return MakeError(ErrorCode::kIo, "cannot sync '" + dir.string() + "' to disk");
  return {};
}

// Process id encoded in a temporary directory's name ".tmp-<stage>-<key>-<pid>-<n>".
pid_t WriterPid(const std::string& name) {
  const auto last = name.rfind('-');
  if (last == std::string::npos || last == 0) return 0;
  const auto before = name.rfind('-', last - 1);
  if (before == std::string::npos) return 0;
  try {
    return static_cast<pid_t>(std::stol(name.substr(before + 1, last - before - 1)));
  } catch (const std::exception&) {
    return 0;
  }
}

}  // namespace

fs::path ArtifactStore::DirFor(std::string_view stage, std::string_view key) const {
  return cache_dir_ / (std::string(stage) + "-" + std::string(key));
}

Expected<ArtifactManifest> ArtifactStore::Verify(std::string_view stage,
                                                 std::string_view key) const {
  const fs::path dir = DirFor(stage, key);
  std::error_code ec;
  if (!fs::is_directory(dir, ec)) {
    return MakeError(ErrorCode::kNotFound, "no cached '" + std::string(stage) + "' artifact");
  }
  const fs::path manifest_path = dir / kManifestFileName;
  auto corrupt = [&](const std::string& why) -> Expected<ArtifactManifest> {
    return MakeError(ErrorCode::kCorruptData, "cached artifact '" + dir.string() + "' " + why);
  };
  auto text = ReadFileToString(manifest_path);
  if (!text) return corrupt("has no readable manifest.json (an interrupted write?)");
  const nlohmann::json j = nlohmann::json::parse(*text, nullptr, false);
  ArtifactManifest m;
  try {
    if (j.is_discarded() || j.at("format") != "swan-artifact" ||
        j.at("version") != kManifestVersion) {
      return corrupt("has a malformed manifest.json");
    }
    m.stage = j.at("stage").get<std::string>();
    m.key = j.at("key").get<std::string>();
    m.backend = j.at("backend").get<std::string>();
    for (const auto& f : j.at("files")) {
      m.files.push_back(ArtifactFile{f.at("path").get<std::string>(),
                                     f.at("size_bytes").get<std::uintmax_t>(),
                                     f.at("checksum").get<std::string>()});
    }
    m.content_hash = j.at("content_hash").get<std::string>();
    m.diagnostics = j.at("diagnostics").get<Diagnostics>();
    m.compute_seconds = j.at("compute_seconds").get<double>();
  } catch (const nlohmann::json::exception& e) {
    return corrupt(std::string("has a malformed manifest.json: ") + e.what());
  }
  if (m.stage != stage || m.key != key) return corrupt("has a manifest for another artifact");
  if (ContentHash(m.files) != m.content_hash) return corrupt("has an inconsistent manifest.json");
  for (const auto& f : m.files) {
    const fs::path path = dir / f.path;
    const auto size = fs::file_size(path, ec);
    if (ec) return corrupt("is missing its file '" + f.path + "'");
    if (size != f.size_bytes) {
      return corrupt("has a changed file '" + f.path + "' (" + std::to_string(size) +
                     " bytes, manifest says " + std::to_string(f.size_bytes) + ")");
    }
    auto checksum = HashFile(path);
    if (!checksum) return corrupt("has an unreadable file '" + f.path + "'");
    if (*checksum != f.checksum)
      return corrupt("has a file '" + f.path + "' that fails its checksum");
  }
  return m;
}

Expected<fs::path> ArtifactStore::BeginWrite(std::string_view stage, std::string_view key) const {
  static std::atomic<unsigned> counter{0};
  const fs::path dir =
      cache_dir_ / (std::string(kTempPrefix) + std::string(stage) + "-" + std::string(key) + "-" +
                    std::to_string(::getpid()) + "-" + std::to_string(counter++));
  std::error_code ec;
  fs::remove_all(dir, ec);
  fs::create_directories(dir, ec);
  if (ec) {
    return MakeError(ErrorCode::kIo,
                     "cannot create the cache directory '" + dir.string() + "': " + ec.message());
  }
  return dir;
}

Expected<ArtifactManifest> ArtifactStore::Commit(const fs::path& temp_dir, std::string_view stage,
                                                 std::string_view key, std::string_view backend,
                                                 const Diagnostics& diagnostics,
                                                 double compute_seconds) const {
  ArtifactManifest m;
  m.stage = stage;
  m.key = key;
  m.backend = backend;
  m.diagnostics = diagnostics;
  m.compute_seconds = compute_seconds;
  std::error_code ec;
  std::vector<fs::path> paths;
  for (auto it = fs::recursive_directory_iterator(temp_dir, ec);
       !ec && it != fs::recursive_directory_iterator(); it.increment(ec)) {
    if (!it->is_regular_file()) continue;
    if (it->path().lexically_relative(temp_dir).generic_string() == kManifestFileName) continue;
    paths.push_back(it->path());
  }
  if (ec) {
    return MakeError(ErrorCode::kIo, "cannot list '" + temp_dir.string() + "': " + ec.message());
  }
  // Durable before the rename: a few files are fsynced one by one; an artifact of many files
  // (the planner's per-drone CSVs) is flushed with one syncfs of its file system, because each
  // fsync on ext4 waits for a journal commit of its own (2,000 CSVs: 23 s of fsync measured).
  if (paths.size() > kPerFileSyncLimit) {
    if (auto synced = SyncFileSystemOf(temp_dir); !synced) {
      return tl::unexpected<Error>(synced.error());
    }
  }
  for (const fs::path& path : paths) {
    if (paths.size() <= kPerFileSyncLimit) {
      if (auto synced = SyncFile(path); !synced) return tl::unexpected<Error>(synced.error());
    }
    auto checksum = HashFile(path);
    if (!checksum) return tl::unexpected<Error>(checksum.error());
    m.files.push_back(ArtifactFile{path.lexically_relative(temp_dir).generic_string(),
                                   fs::file_size(path), *checksum});
  }
  std::sort(m.files.begin(), m.files.end(),
            [](const ArtifactFile& a, const ArtifactFile& b) { return a.path < b.path; });
  m.content_hash = ContentHash(m.files);
  if (auto written = WriteFileAtomic(temp_dir / kManifestFileName, ToJson(m).dump(2) + "\n");
      !written) {
    return tl::unexpected<Error>(written.error());
  }

  const fs::path final_dir = DirFor(stage, key);
  if (fs::exists(final_dir, ec)) {
    // Only an artifact that failed Verify is ever replaced; move it aside first so the rename
    // below is atomic, then delete it.
    const fs::path trash = cache_dir_ / (std::string(kTrashPrefix) + final_dir.filename().string() +
                                         "-" + std::to_string(::getpid()));
    fs::remove_all(trash, ec);
    fs::rename(final_dir, trash, ec);
    if (ec) {
      return MakeError(ErrorCode::kIo,
                       "cannot replace '" + final_dir.string() + "': " + ec.message());
    }
    fs::remove_all(trash, ec);
  }
  fs::rename(temp_dir, final_dir, ec);
  if (ec) {
    return MakeError(ErrorCode::kIo, "cannot move the new artifact into '" + final_dir.string() +
                                         "': " + ec.message());
  }
  if (auto synced = SyncDirectory(cache_dir_); !synced)
    return tl::unexpected<Error>(synced.error());
  return m;
}

void ArtifactStore::Abandon(const fs::path& temp_dir) const {
  std::error_code ec;
  fs::remove_all(temp_dir, ec);
}

int ArtifactStore::CleanStale() const {
  int removed = 0;
  std::error_code ec;
  if (!fs::is_directory(cache_dir_, ec)) return 0;
  for (const auto& entry : fs::directory_iterator(cache_dir_, ec)) {
    const std::string name = entry.path().filename().string();
    const bool temp = name.starts_with(kTempPrefix);
    if (!temp && !name.starts_with(kTrashPrefix)) continue;
    const pid_t pid = WriterPid(name);
    const bool alive =
        temp && pid > 0 && pid != ::getpid() && (::kill(pid, 0) == 0 || errno == EPERM);
    if (alive) continue;  // another process is still writing it
    if (temp && pid == ::getpid()) continue;
    std::error_code remove_ec;
    fs::remove_all(entry.path(), remove_ec);
    if (!remove_ec) ++removed;
  }
  return removed;
}

}  // namespace swan::pipeline
