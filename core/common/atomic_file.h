// Crash-safe file writes: data goes to a temporary file in the same directory, is flushed to disk
// (fsync), and is renamed over the destination, then the directory entry is synced. A reader sees
// either the old file or the complete new one, never a partial write, even if the process is
// killed or the machine loses power mid-way. Temporary files are named ".<name>.tmp-<pid>-<n>".
#pragma once

#include <cstddef>
#include <filesystem>
#include <functional>
#include <span>
#include <string_view>

#include "core/common/error.h"

namespace swan {

// Writes `bytes` to `path` atomically. Creates missing parent directories.
Expected<void> WriteFileAtomic(const std::filesystem::path& path, std::span<const std::byte> bytes);
Expected<void> WriteFileAtomic(const std::filesystem::path& path, std::string_view text);

// Streams content through `write`, which gets a FILE* positioned at the start of the temporary
// file and returns false (or an error) to abandon the write; the destination is then untouched.
Expected<void> WriteFileAtomicWith(const std::filesystem::path& path,
                                   const std::function<Expected<void>(std::FILE*)>& write);

// Writes `text` to `path` with no temporary file and no fsync, for files inside a staging folder
// that is made durable and visible as a whole afterwards (the pipeline's ArtifactStore::Commit
// syncs every file, then renames the folder into place): a stage writing thousands of files
// would otherwise wait on three fsyncs per file. Creates missing parent directories; on a
// failed write the partial file is removed. kIo naming the file.
Expected<void> WriteStagedFile(const std::filesystem::path& path, std::string_view text);

// fsyncs a directory so that renames into it survive a crash.
Expected<void> SyncDirectory(const std::filesystem::path& dir);

// Reads a whole file; kNotFound if missing, kIo if unreadable.
Expected<std::string> ReadFileToString(const std::filesystem::path& path);

}  // namespace swan
