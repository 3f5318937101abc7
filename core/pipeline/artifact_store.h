// The artifact cache: cache/<stage>-<key>/ directories, each with a manifest.json that lists
// every file with its size and XXH3-128 checksum.
//
// Commit protocol (crash-safe): a stage writes into cache/.tmp-<stage>-<key>-<pid>-<n>/; Commit
// fsyncs every file, writes manifest.json last, renames the directory into place and fsyncs the
// cache directory. A directory without a valid manifest, or whose files do not match it, is never
// trusted: Verify reports it and the pipeline recomputes it. Temporary directories left by a
// killed process are removed by CleanStale().
#pragma once

#include <filesystem>
#include <string>
#include <vector>

#include "core/common/diagnostic.h"
#include "core/common/error.h"

namespace swan::pipeline {

inline constexpr std::string_view kManifestFileName = "manifest.json";

struct ArtifactFile {
  std::string path;  // relative to the artifact directory, '/'-separated
  std::uintmax_t size_bytes = 0;
  std::string checksum;
};

struct ArtifactManifest {
  std::string stage;
  std::string key;
  std::string backend;
  std::vector<ArtifactFile> files;  // sorted by path
  // Hash of the file list and checksums: what downstream cache keys depend on.
  std::string content_hash;
  Diagnostics diagnostics;  // replayed on a cache hit
  double compute_seconds = 0.0;
};

class ArtifactStore {
 public:
  explicit ArtifactStore(std::filesystem::path cache_dir) : cache_dir_(std::move(cache_dir)) {}

  [[nodiscard]] const std::filesystem::path& CacheDir() const { return cache_dir_; }
  [[nodiscard]] std::filesystem::path DirFor(std::string_view stage, std::string_view key) const;

  // The manifest of a complete, intact artifact. kNotFound if there is none; kCorruptData (naming
  // the file) if the manifest is unreadable or a file is missing, resized or changed.
  [[nodiscard]] Expected<ArtifactManifest> Verify(std::string_view stage,
                                                  std::string_view key) const;

  // A new, empty temporary directory to write the artifact into.
  [[nodiscard]] Expected<std::filesystem::path> BeginWrite(std::string_view stage,
                                                           std::string_view key) const;
  // Seals `temp_dir` as the artifact (stage, key), replacing a corrupt one if present: every file
  // is made durable (an fsync each, or one syncfs when there are many), checksummed into the
  // manifest, and the folder renamed into place, so files inside it may be written plainly
  // (WriteStagedFile).
  [[nodiscard]] Expected<ArtifactManifest> Commit(const std::filesystem::path& temp_dir,
                                                  std::string_view stage, std::string_view key,
                                                  std::string_view backend,
                                                  const Diagnostics& diagnostics,
                                                  double compute_seconds) const;
  // Deletes a temporary directory (after a failure or cancellation).
  void Abandon(const std::filesystem::path& temp_dir) const;
  // Removes temporary directories whose writing process no longer runs. Returns how many.
  int CleanStale() const;

 private:
  std::filesystem::path cache_dir_;
};

}  // namespace swan::pipeline
