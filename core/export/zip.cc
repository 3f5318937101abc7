#include "core/export/zip.h"

#include <zlib.h>

#include <limits>

#include "core/export/crazyflie_format.h"

namespace swan::export_ {
namespace {

constexpr std::uint32_t kLocalSignature = 0x04034b50;
constexpr std::uint32_t kCentralSignature = 0x02014b50;
constexpr std::uint32_t kEndSignature = 0x06054b50;
constexpr std::uint16_t kVersion = 20;  // 2.0: deflate
constexpr std::uint16_t kStored = 0;
constexpr std::uint16_t kDeflated = 8;
// MS-DOS date 1980-01-01, time 00:00.
constexpr std::uint16_t kDosDate = (0 << 9) | (1 << 5) | 1;
constexpr std::uint16_t kDosTime = 0;
constexpr std::size_t kLocalHeaderBytes = 30;
constexpr std::size_t kCentralHeaderBytes = 46;
constexpr std::size_t kEndBytes = 22;
constexpr std::size_t kMaxDeflateRatio = 1032;

std::uint32_t Crc32(std::string_view data) {
  uLong crc = crc32(0L, Z_NULL, 0);
  std::size_t done = 0;
  while (done < data.size()) {
    const auto chunk = static_cast<uInt>(
        std::min<std::size_t>(data.size() - done, std::numeric_limits<uInt>::max()));
    crc = crc32(crc, reinterpret_cast<const Bytef*>(data.data() + done), chunk);
    done += chunk;
  }
  return static_cast<std::uint32_t>(crc);
}

Expected<std::string> RawDeflate(std::string_view data) {
  z_stream zs{};
  if (deflateInit2(&zs, Z_DEFAULT_COMPRESSION, Z_DEFLATED, -15, 8, Z_DEFAULT_STRATEGY) != Z_OK) {
    return MakeError(ErrorCode::kInternal, "zip: zlib deflateInit2 failed");
  }
  std::string out(deflateBound(&zs, static_cast<uLong>(data.size())), '\0');
  zs.next_in = reinterpret_cast<Bytef*>(const_cast<char*>(data.data()));
  zs.avail_in = static_cast<uInt>(data.size());
  zs.next_out = reinterpret_cast<Bytef*>(out.data());
  zs.avail_out = static_cast<uInt>(out.size());
  const int rc = deflate(&zs, Z_FINISH);
  const auto written = zs.total_out;
  deflateEnd(&zs);
  if (rc != Z_STREAM_END) return MakeError(ErrorCode::kInternal, "zip: zlib deflate failed");
  out.resize(written);
  return out;
}

void Put16(std::string& out, std::uint16_t v) {
  out += static_cast<char>(v & 0xFF);
  out += static_cast<char>(v >> 8);
}

void Put32(std::string& out, std::uint32_t v) {
  for (int i = 0; i < 4; ++i) out += static_cast<char>((v >> (8 * i)) & 0xFF);
}

Error Corrupt(const std::string& what) {
  return Error{ErrorCode::kCorruptData, "zip archive: " + what};
}

}  // namespace

Expected<std::string> WriteZip(const std::vector<ZipEntry>& entries, bool deflate) {
  if (entries.size() > 0xFFFF) {
    return MakeError(ErrorCode::kInvalidArgument, "zip: more than 65535 entries");
  }
  std::string out;
  std::string central;
  for (const ZipEntry& entry : entries) {
    if (entry.name.empty() || entry.name.size() > 0xFFFF || entry.name[0] == '/') {
      return MakeError(ErrorCode::kInvalidArgument, "zip: invalid entry name '" + entry.name + "'");
    }
    if (entry.data.size() >= 0xFFFFFFFFull) {
      return MakeError(ErrorCode::kInvalidArgument,
                       "zip: entry '" + entry.name + "' is over 4 GiB");
    }
    const std::uint32_t crc = Crc32(entry.data);
    std::uint16_t method = kStored;
    std::string compressed;
    if (deflate) {
      auto packed = RawDeflate(entry.data);
      if (!packed) return tl::unexpected(packed.error());
      if (packed->size() < entry.data.size()) {
        method = kDeflated;
        compressed = std::move(*packed);
      }
    }
    const std::string& body = method == kDeflated ? compressed : entry.data;
    if (out.size() >= 0xFFFFFFFFull) {
      return MakeError(ErrorCode::kInvalidArgument, "zip: archive over 4 GiB");
    }
    const auto offset = static_cast<std::uint32_t>(out.size());
    const auto header = [&](std::string& h, bool is_central) {
      Put32(h, is_central ? kCentralSignature : kLocalSignature);
      if (is_central) Put16(h, kVersion);  // version made by
      Put16(h, kVersion);                  // version needed
      Put16(h, 0);                         // flags
      Put16(h, method);
      Put16(h, kDosTime);
      Put16(h, kDosDate);
      Put32(h, crc);
      Put32(h, static_cast<std::uint32_t>(body.size()));
      Put32(h, static_cast<std::uint32_t>(entry.data.size()));
      Put16(h, static_cast<std::uint16_t>(entry.name.size()));
      Put16(h, 0);  // extra
      if (is_central) {
        Put16(h, 0);  // comment
        Put16(h, 0);  // disk
        Put16(h, 0);  // internal attributes
        Put32(h, 0);  // external attributes
        Put32(h, offset);
      }
      h += entry.name;
    };
    header(out, false);
    out += body;
    header(central, true);
  }
  const auto central_offset = static_cast<std::uint32_t>(out.size());
  out += central;
  Put32(out, kEndSignature);
  Put16(out, 0);
  Put16(out, 0);
  Put16(out, static_cast<std::uint16_t>(entries.size()));
  Put16(out, static_cast<std::uint16_t>(entries.size()));
  Put32(out, static_cast<std::uint32_t>(central.size()));
  Put32(out, central_offset);
  Put16(out, 0);
  return out;
}

Expected<std::vector<ZipEntry>> ReadZip(std::span<const std::uint8_t> bytes,
                                        std::size_t max_entry_bytes) {
  if (bytes.size() < kEndBytes) return tl::unexpected(Corrupt("too short for an end record"));
  // The end record sits at the end, before a comment of at most 65535 bytes.
  std::size_t end = bytes.size() - kEndBytes + 1;
  bool found = false;
  const std::size_t lowest =
      bytes.size() > kEndBytes + 0xFFFF ? bytes.size() - kEndBytes - 0xFFFF : 0;
  while (end-- > lowest) {
    if (ReadU32(bytes.data() + end) == kEndSignature) {
      found = true;
      break;
    }
  }
  if (!found) return tl::unexpected(Corrupt("no end-of-central-directory record"));
  const std::uint8_t* e = bytes.data() + end;
  const std::size_t count = ReadU16(e + 10);
  const std::size_t central_size = ReadU32(e + 12);
  const std::size_t central_offset = ReadU32(e + 16);
  if (central_offset > end || central_size > end - central_offset) {
    return tl::unexpected(Corrupt("the central directory lies outside the file"));
  }
  std::vector<ZipEntry> entries;
  std::size_t p = central_offset;
  const std::size_t central_end = central_offset + central_size;
  for (std::size_t i = 0; i < count; ++i) {
    if (p + kCentralHeaderBytes > central_end || ReadU32(bytes.data() + p) != kCentralSignature) {
      return tl::unexpected(
          Corrupt("central directory entry " + std::to_string(i) + " is malformed"));
    }
    const std::uint8_t* c = bytes.data() + p;
    const std::uint16_t flags = ReadU16(c + 8);
    const std::uint16_t method = ReadU16(c + 10);
    const std::uint32_t crc = ReadU32(c + 16);
    const std::size_t packed_size = ReadU32(c + 20);
    const std::size_t size = ReadU32(c + 24);
    const std::size_t name_len = ReadU16(c + 28);
    const std::size_t extra_len = ReadU16(c + 30);
    const std::size_t comment_len = ReadU16(c + 32);
    const std::size_t local = ReadU32(c + 42);
    if (p + kCentralHeaderBytes + name_len + extra_len + comment_len > central_end) {
      return tl::unexpected(
          Corrupt("central directory entry " + std::to_string(i) + " is truncated"));
    }
    ZipEntry entry;
    entry.name.assign(reinterpret_cast<const char*>(c + kCentralHeaderBytes), name_len);
    p += kCentralHeaderBytes + name_len + extra_len + comment_len;
    if ((flags & 1) != 0) return tl::unexpected(Corrupt("entry '" + entry.name + "' is encrypted"));
    if (size > max_entry_bytes) {
      return tl::unexpected(Corrupt("entry '" + entry.name + "' is larger than the limit"));
    }
    if (local + kLocalHeaderBytes > bytes.size() ||
        ReadU32(bytes.data() + local) != kLocalSignature) {
      return tl::unexpected(Corrupt("entry '" + entry.name + "' has no local header"));
    }
    const std::size_t data_at = local + kLocalHeaderBytes + ReadU16(bytes.data() + local + 26) +
                                ReadU16(bytes.data() + local + 28);
    if (data_at > bytes.size() || packed_size > bytes.size() - data_at) {
      return tl::unexpected(Corrupt("entry '" + entry.name + "' runs past the end of the file"));
    }
    const std::uint8_t* data = bytes.data() + data_at;
    if (method == kStored) {
      if (packed_size != size) {
        return tl::unexpected(Corrupt("stored entry '" + entry.name + "' has inconsistent sizes"));
      }
      entry.data.assign(reinterpret_cast<const char*>(data), size);
    } else if (method == kDeflated) {
      // Deflate cannot expand data by more than about 1032:1; a larger claim is a lie (and a
      // request for a huge buffer).
      if (size > (packed_size + 1) * kMaxDeflateRatio) {
        return tl::unexpected(Corrupt("entry '" + entry.name + "' claims an impossible size"));
      }
      entry.data.assign(size, '\0');
      z_stream zs{};
      if (inflateInit2(&zs, -15) != Z_OK)
        return MakeError(ErrorCode::kInternal, "zip: inflateInit2 failed");
      zs.next_in = const_cast<Bytef*>(data);
      zs.avail_in = static_cast<uInt>(packed_size);
      zs.next_out = reinterpret_cast<Bytef*>(entry.data.data());
      zs.avail_out = static_cast<uInt>(size);
      const int rc = inflate(&zs, Z_FINISH);
      const auto produced = zs.total_out;
      inflateEnd(&zs);
      if (rc != Z_STREAM_END || produced != size) {
        return tl::unexpected(Corrupt("entry '" + entry.name + "' does not inflate to its size"));
      }
    } else {
      return tl::unexpected(Corrupt("entry '" + entry.name + "' uses compression method " +
                                    std::to_string(method) + " (only stored and deflate)"));
    }
    if (Crc32(entry.data) != crc) {
      return tl::unexpected(Corrupt("entry '" + entry.name + "' fails its CRC-32"));
    }
    entries.push_back(std::move(entry));
  }
  return entries;
}

}  // namespace swan::export_
