#include "core/common/hash.h"

#include <xxhash.h>

#include <array>
#include <cstdio>
#include <fstream>
#include <vector>

namespace swan {

struct Hasher::State {
  XXH3_state_t* xxh = XXH3_createState();
  ~State() { XXH3_freeState(xxh); }
};

Hasher::Hasher() : state_(std::make_unique<State>()) { XXH3_128bits_reset(state_->xxh); }
Hasher::~Hasher() = default;
Hasher::Hasher(Hasher&&) noexcept = default;
Hasher& Hasher::operator=(Hasher&&) noexcept = default;

Hasher& Hasher::Update(std::span<const std::byte> bytes) {
  XXH3_128bits_update(state_->xxh, bytes.data(), bytes.size());
  return *this;
}

Hasher& Hasher::Update(std::string_view text) {
  XXH3_128bits_update(state_->xxh, text.data(), text.size());
  return *this;
}

Hasher& Hasher::UpdateField(std::string_view text) {
  const std::uint64_t size = text.size();
  XXH3_128bits_update(state_->xxh, &size, sizeof(size));
  return Update(text);
}

std::string Hasher::HexDigest() const {
  const XXH128_hash_t h = XXH3_128bits_digest(state_->xxh);
  std::array<char, 33> buf{};
  std::snprintf(buf.data(), buf.size(), "%016llx%016llx", static_cast<unsigned long long>(h.high64),
                static_cast<unsigned long long>(h.low64));
  return std::string(buf.data(), 32);
}

std::string HashBytes(std::span<const std::byte> bytes) {
  return Hasher().Update(bytes).HexDigest();
}

std::string HashText(std::string_view text) { return Hasher().Update(text).HexDigest(); }

Expected<std::string> HashFile(const std::filesystem::path& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) return MakeError(ErrorCode::kIo, "cannot open '" + path.string() + "' for reading");
  Hasher hasher;
  std::vector<char> buf(1 << 20);
  while (in) {
    in.read(buf.data(), static_cast<std::streamsize>(buf.size()));
    const auto got = in.gcount();
    if (got > 0) hasher.Update(std::string_view(buf.data(), static_cast<std::size_t>(got)));
  }
  if (in.bad()) return MakeError(ErrorCode::kIo, "error while reading '" + path.string() + "'");
  return hasher.HexDigest();
}

}  // namespace swan
