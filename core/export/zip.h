// A minimal ZIP archive writer and reader for Skybrush .skyc files (reference §6.1): no
// encryption, no ZIP64, entries stored or deflated (zlib), fixed timestamps (1980-01-01) so the
// same entries give the same bytes.
#pragma once

#include <cstddef>
#include <cstdint>
#include <span>
#include <string>
#include <vector>

#include "core/common/error.h"

namespace swan::export_ {

struct ZipEntry {
  std::string name;  // forward slashes, no leading slash
  std::string data;
};

// `deflate`: compress each entry (kept stored when deflate does not make it smaller).
// kInvalidArgument for an empty or over-long name, over 65535 entries or an entry over 4 GiB;
// kInternal if zlib fails.
Expected<std::string> WriteZip(const std::vector<ZipEntry>& entries, bool deflate = true);

// Reads every entry through the central directory, checking each CRC-32. An entry may inflate to
// at most `max_entry_bytes`. kCorruptData naming the fault for anything malformed.
inline constexpr std::size_t kMaxZipEntryBytes = std::size_t{1} << 30;
Expected<std::vector<ZipEntry>> ReadZip(std::span<const std::uint8_t> bytes,
                                        std::size_t max_entry_bytes = kMaxZipEntryBytes);

}  // namespace swan::export_
