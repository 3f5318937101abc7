// Content hashing for the artifact cache and for checksums (XXH3, 128-bit, via libxxhash).
//
// Not cryptographic: it detects corruption and keys the cache; it does not defend against an
// adversary who crafts collisions. Digests print as 32 lower-case hex digits.
#pragma once

#include <cstddef>
#include <cstdint>
#include <filesystem>
#include <memory>
#include <span>
#include <string>
#include <string_view>

#include "core/common/error.h"

namespace swan {

class Hasher {
 public:
  Hasher();
  ~Hasher();
  Hasher(const Hasher&) = delete;
  Hasher& operator=(const Hasher&) = delete;
  Hasher(Hasher&&) noexcept;
  Hasher& operator=(Hasher&&) noexcept;

  Hasher& Update(std::span<const std::byte> bytes);
  Hasher& Update(std::string_view text);
  // Hashes a length prefix before the text, so ("ab", "c") and ("a", "bc") differ.
  Hasher& UpdateField(std::string_view text);
  // 32 hex digits.
  [[nodiscard]] std::string HexDigest() const;

 private:
  struct State;
  std::unique_ptr<State> state_;
};

std::string HashBytes(std::span<const std::byte> bytes);
std::string HashText(std::string_view text);
// Streams the file; kIo if it cannot be read.
Expected<std::string> HashFile(const std::filesystem::path& path);

}  // namespace swan
