#include "core/common/npy.h"

#include <array>
#include <bit>
#include <cctype>
#include <cerrno>
#include <cstdio>
#include <cstring>
#include <fstream>
#include <limits>
#include <optional>
#include <span>
#include <type_traits>

#include "core/common/atomic_file.h"

namespace swan {
namespace fs = std::filesystem;

// The element bytes are written and read as they lie in memory, which is only the .npy
// little-endian layout on little-endian hosts.
static_assert(std::endian::native == std::endian::little, "npy I/O assumes a little-endian host");

namespace {

constexpr std::array<char, 6> kMagic = {'\x93', 'N', 'U', 'M', 'P', 'Y'};
// Magic, two version bytes: the length field follows.
constexpr std::size_t kPreambleBytes = kMagic.size() + 2;
// numpy pads the header so that the data starts on a 64-byte boundary (for memory mapping).
constexpr std::size_t kHeaderAlignment = 64;
// numpy itself refuses headers above 10000 bytes by default; anything near this is corruption.
constexpr std::uint32_t kMaxHeaderBytes = 1U << 20;

struct NpyHeader {
  std::string descr;
  bool fortran_order = false;
  std::vector<std::int64_t> shape;
};

// A recursive-descent parser for the Python dict literal numpy writes, e.g.
// "{'descr': '<f8', 'fortran_order': False, 'shape': (2, 3), }". It accepts exactly the three
// keys numpy requires, in any order, with either quote style and arbitrary whitespace.
class HeaderParser {
 public:
  explicit HeaderParser(std::string_view text) : text_(text) {}

  // Returns the parsed header or a description of the first problem.
  tl::expected<NpyHeader, std::string> Parse() {
    NpyHeader header;
    bool has_descr = false;
    bool has_fortran = false;
    bool has_shape = false;
    if (!Consume('{')) return tl::unexpected<std::string>("the header does not start with '{'");
    while (true) {
      if (Consume('}')) break;
      auto key = ParseString();
      if (!key) return tl::unexpected<std::string>("expected a quoted key in the header");
      if (!Consume(':'))
        return tl::unexpected<std::string>("expected ':' after key '" + *key + "'");
      if (*key == "descr") {
        auto descr = ParseString();
        if (!descr) return tl::unexpected<std::string>("'descr' is not a string");
        header.descr = *descr;
        has_descr = true;
      } else if (*key == "fortran_order") {
        auto fortran = ParseBool();
        if (!fortran) return tl::unexpected<std::string>("'fortran_order' is not True or False");
        header.fortran_order = *fortran;
        has_fortran = true;
      } else if (*key == "shape") {
        auto shape = ParseShape();
        if (!shape) return tl::unexpected<std::string>("'shape' is not a tuple of integers");
        header.shape = std::move(*shape);
        has_shape = true;
      } else {
        return tl::unexpected<std::string>("unexpected key '" + *key + "' in the header");
      }
      if (Consume(',')) continue;
      if (Consume('}')) break;
      return tl::unexpected<std::string>("expected ',' or '}' in the header");
    }
    SkipSpace();
    if (pos_ != text_.size()) {
      return tl::unexpected<std::string>("unexpected text after the header's closing '}'");
    }
    if (!has_descr || !has_fortran || !has_shape) {
      return tl::unexpected<std::string>(
          "the header lacks one of the keys 'descr', 'fortran_order', 'shape'");
    }
    return header;
  }

 private:
  void SkipSpace() {
    while (pos_ < text_.size() && std::isspace(static_cast<unsigned char>(text_[pos_]))) ++pos_;
  }

  bool Consume(char c) {
    SkipSpace();
    if (pos_ < text_.size() && text_[pos_] == c) {
      ++pos_;
      return true;
    }
    return false;
  }

  bool ConsumeWord(std::string_view word) {
    SkipSpace();
    if (text_.substr(pos_, word.size()) != word) return false;
    pos_ += word.size();
    return true;
  }

  std::optional<std::string> ParseString() {
    SkipSpace();
    if (pos_ >= text_.size() || (text_[pos_] != '\'' && text_[pos_] != '"')) return std::nullopt;
    const char quote = text_[pos_++];
    const std::size_t end = text_.find(quote, pos_);
    if (end == std::string_view::npos) return std::nullopt;
    std::string value(text_.substr(pos_, end - pos_));
    pos_ = end + 1;
    return value;
  }

  std::optional<bool> ParseBool() {
    if (ConsumeWord("True")) return true;
    if (ConsumeWord("False")) return false;
    return std::nullopt;
  }

  std::optional<std::int64_t> ParseInteger() {
    SkipSpace();
    const std::size_t begin = pos_;
    std::int64_t value = 0;
    while (pos_ < text_.size() && std::isdigit(static_cast<unsigned char>(text_[pos_]))) {
      const int digit = text_[pos_] - '0';
      if (value > (std::numeric_limits<std::int64_t>::max() - digit) / 10) return std::nullopt;
      value = value * 10 + digit;
      ++pos_;
    }
    if (pos_ == begin) return std::nullopt;
    // Python 2 era files mark long integers with an 'L' suffix.
    if (pos_ < text_.size() && text_[pos_] == 'L') ++pos_;
    return value;
  }

  std::optional<std::vector<std::int64_t>> ParseShape() {
    if (!Consume('(')) return std::nullopt;
    std::vector<std::int64_t> shape;
    while (true) {
      if (Consume(')')) return shape;
      auto extent = ParseInteger();
      if (!extent) return std::nullopt;
      shape.push_back(*extent);
      if (Consume(',')) continue;
      if (Consume(')')) return shape;
      return std::nullopt;
    }
  }

  std::string_view text_;
  std::size_t pos_ = 0;
};

// Python's tuple spelling: "()", "(5,)", "(2, 3)".
std::string ShapeText(const std::vector<std::int64_t>& shape) {
  if (shape.size() == 1) return "(" + std::to_string(shape[0]) + ",)";
  std::string text = "(";
  for (std::size_t i = 0; i < shape.size(); ++i) {
    if (i > 0) text += ", ";
    text += std::to_string(shape[i]);
  }
  return text + ")";
}

// The descr numpy writes is canonical; the byte-order mark '=' (native) and, for one-byte types,
// '<' / '|' are equivalent on a little-endian host, so they are all accepted on reading.
bool DescrMatches(std::string_view found, std::string_view expected) {
  if (found.size() != expected.size() || found.empty()) return false;
  if (found.substr(1) != expected.substr(1)) return false;
  const char order = found[0];
  if (expected[0] == '|') return order == '|' || order == '<' || order == '=' || order == '>';
  return order == '<' || order == '=';
}

Error Corrupt(const fs::path& path, const std::string& what) {
  return Error{ErrorCode::kCorruptData,
               "'" + path.string() + "' is not a valid .npy file: " + what};
}

std::string BuildHeader(std::string_view descr, const std::vector<std::int64_t>& shape,
                        int* major_version) {
  std::string dict = "{'descr': '" + std::string(descr) +
                     "', 'fortran_order': False, 'shape': " + ShapeText(shape) + ", }";
  *major_version = 1;
  std::size_t length_bytes = 2;
  // Version 1.0 stores the header length in 16 bits; longer headers (very high-dimensional
  // shapes) need version 2.0's 32-bit field.
  auto padded_size = [&](std::size_t length_field) {
    const std::size_t unpadded = kPreambleBytes + length_field + dict.size() + 1;
    return (unpadded + kHeaderAlignment - 1) / kHeaderAlignment * kHeaderAlignment -
           kPreambleBytes - length_field;
  };
  if (padded_size(length_bytes) > std::numeric_limits<std::uint16_t>::max()) {
    *major_version = 2;
    length_bytes = 4;
  }
  const std::size_t header_size = padded_size(length_bytes);
  dict.resize(header_size - 1, ' ');
  dict.push_back('\n');

  std::string out(kMagic.begin(), kMagic.end());
  out.push_back(static_cast<char>(*major_version));
  out.push_back('\0');
  for (std::size_t i = 0; i < length_bytes; ++i) {
    out.push_back(static_cast<char>((header_size >> (8 * i)) & 0xFF));
  }
  return out + dict;
}

}  // namespace

template <typename T>
std::string_view NpyDtype() {
  if constexpr (std::is_same_v<T, float>) {
    return "<f4";
  } else if constexpr (std::is_same_v<T, double>) {
    return "<f8";
  } else if constexpr (std::is_same_v<T, std::int32_t>) {
    return "<i4";
  } else if constexpr (std::is_same_v<T, std::int64_t>) {
    return "<i8";
  } else if constexpr (std::is_same_v<T, std::uint8_t>) {
    return "|u1";
  } else if constexpr (std::is_same_v<T, std::uint16_t>) {
    return "<u2";
  } else {
    static_assert(std::is_same_v<T, bool>, "unsupported npy element type");
    static_assert(sizeof(bool) == 1, "numpy stores bool as one byte");
    return "|b1";
  }
}

std::int64_t NpyElementCount(const std::vector<std::int64_t>& shape) {
  std::int64_t count = 1;
  for (const std::int64_t extent : shape) {
    if (extent < 0) return -1;
    if (extent != 0 && count > std::numeric_limits<std::int64_t>::max() / extent) return -1;
    count *= extent;
  }
  return count;
}

template <typename T>
Expected<void> WriteNpy(const fs::path& path, const NpyArray<T>& array) {
  const std::int64_t count = NpyElementCount(array.shape);
  if (count < 0 || static_cast<std::uint64_t>(count) != array.data.size()) {
    return MakeError(ErrorCode::kInvalidArgument,
                     "cannot write '" + path.string() + "': shape " + ShapeText(array.shape) +
                         " does not match the " + std::to_string(array.data.size()) +
                         " elements given");
  }
  int major_version = 1;
  const std::string header = BuildHeader(NpyDtype<T>(), array.shape, &major_version);
  return WriteFileAtomicWith(path, [&](std::FILE* file) -> Expected<void> {
    auto write_error = [&]() {
      return MakeError(ErrorCode::kIo,
                       "cannot write '" + path.string() + "': " + std::strerror(errno));
    };
    if (std::fwrite(header.data(), 1, header.size(), file) != header.size()) return write_error();
    if (array.data.empty()) return {};
    if constexpr (std::is_same_v<T, bool>) {
      std::vector<std::uint8_t> bytes(array.data.begin(), array.data.end());
      if (std::fwrite(bytes.data(), 1, bytes.size(), file) != bytes.size()) return write_error();
    } else {
      if (std::fwrite(array.data.data(), sizeof(T), array.data.size(), file) != array.data.size()) {
        return write_error();
      }
    }
    return {};
  });
}

template <typename T>
Expected<NpyArray<T>> ReadNpy(const fs::path& path) {
  std::error_code ec;
  if (!fs::exists(path, ec)) {
    return MakeError(ErrorCode::kNotFound, "file '" + path.string() + "' does not exist");
  }
  const std::uintmax_t file_size = fs::file_size(path, ec);
  if (ec) return MakeError(ErrorCode::kIo, "cannot read '" + path.string() + "': " + ec.message());
  std::ifstream in(path, std::ios::binary);
  if (!in) return MakeError(ErrorCode::kIo, "cannot open '" + path.string() + "' for reading");

  std::array<char, kPreambleBytes> preamble{};
  if (!in.read(preamble.data(), preamble.size()) ||
      !std::equal(kMagic.begin(), kMagic.end(), preamble.begin())) {
    return tl::unexpected(Corrupt(path, "it does not start with the \\x93NUMPY magic string"));
  }
  const int major_version = static_cast<unsigned char>(preamble[6]);
  std::size_t length_bytes = 0;
  if (major_version == 1) {
    length_bytes = 2;
  } else if (major_version == 2 || major_version == 3) {
    length_bytes = 4;
  } else {
    return tl::unexpected(
        Corrupt(path, "format version " + std::to_string(major_version) + " is not supported"));
  }
  std::array<unsigned char, 4> length_field{};
  if (!in.read(reinterpret_cast<char*>(length_field.data()),
               static_cast<std::streamsize>(length_bytes))) {
    return tl::unexpected(Corrupt(path, "the file ends inside the header"));
  }
  std::uint32_t header_size = 0;
  for (std::size_t i = 0; i < length_bytes; ++i) {
    header_size |= static_cast<std::uint32_t>(length_field[i]) << (8 * i);
  }
  const std::uintmax_t data_offset = kPreambleBytes + length_bytes + header_size;
  if (header_size > kMaxHeaderBytes || data_offset > file_size) {
    return tl::unexpected(
        Corrupt(path, "the header length " + std::to_string(header_size) + " exceeds the file"));
  }
  std::string header_text(header_size, '\0');
  if (!in.read(header_text.data(), header_size)) {
    return tl::unexpected(Corrupt(path, "the file ends inside the header"));
  }
  auto header = HeaderParser(header_text).Parse();
  if (!header) return tl::unexpected(Corrupt(path, header.error()));
  if (!DescrMatches(header->descr, NpyDtype<T>())) {
    return MakeError(ErrorCode::kCorruptData, "'" + path.string() + "' holds dtype '" +
                                                  header->descr + "' but dtype '" +
                                                  std::string(NpyDtype<T>()) + "' was expected");
  }
  if (header->fortran_order) {
    return tl::unexpected(Corrupt(path, "Fortran (column-major) order is not supported"));
  }
  const std::int64_t count = NpyElementCount(header->shape);
  if (count < 0) {
    return tl::unexpected(Corrupt(path, "shape " + ShapeText(header->shape) + " is invalid"));
  }
  const std::uintmax_t data_bytes = file_size - data_offset;
  const bool fits = static_cast<std::uintmax_t>(count) <= data_bytes / sizeof(T);
  if (!fits || static_cast<std::uintmax_t>(count) * sizeof(T) != data_bytes) {
    const std::string problem =
        "shape " + ShapeText(header->shape) + " needs " + std::to_string(count) + " elements of " +
        std::to_string(sizeof(T)) + " bytes but the file has " + std::to_string(data_bytes) +
        " data bytes" + (fits ? "" : " (truncated)");
    return tl::unexpected(Corrupt(path, problem));
  }

  NpyArray<T> array;
  array.shape = std::move(header->shape);
  const auto n = static_cast<std::size_t>(count);
  if constexpr (std::is_same_v<T, bool>) {
    std::vector<std::uint8_t> bytes(n);
    if (n > 0 && !in.read(reinterpret_cast<char*>(bytes.data()), static_cast<std::streamsize>(n))) {
      return MakeError(ErrorCode::kIo, "error while reading '" + path.string() + "'");
    }
    array.data.assign(bytes.begin(), bytes.end());
  } else {
    array.data.resize(n);
    if (n > 0 && !in.read(reinterpret_cast<char*>(array.data.data()),
                          static_cast<std::streamsize>(n * sizeof(T)))) {
      return MakeError(ErrorCode::kIo, "error while reading '" + path.string() + "'");
    }
  }
  return array;
}

template std::string_view NpyDtype<float>();
template std::string_view NpyDtype<double>();
template std::string_view NpyDtype<std::int32_t>();
template std::string_view NpyDtype<std::int64_t>();
template std::string_view NpyDtype<std::uint8_t>();
template std::string_view NpyDtype<std::uint16_t>();
template std::string_view NpyDtype<bool>();

template Expected<void> WriteNpy(const fs::path&, const NpyArray<float>&);
template Expected<void> WriteNpy(const fs::path&, const NpyArray<double>&);
template Expected<void> WriteNpy(const fs::path&, const NpyArray<std::int32_t>&);
template Expected<void> WriteNpy(const fs::path&, const NpyArray<std::int64_t>&);
template Expected<void> WriteNpy(const fs::path&, const NpyArray<std::uint8_t>&);
template Expected<void> WriteNpy(const fs::path&, const NpyArray<std::uint16_t>&);
template Expected<void> WriteNpy(const fs::path&, const NpyArray<bool>&);

template Expected<NpyArray<float>> ReadNpy<float>(const fs::path&);
template Expected<NpyArray<double>> ReadNpy<double>(const fs::path&);
template Expected<NpyArray<std::int32_t>> ReadNpy<std::int32_t>(const fs::path&);
template Expected<NpyArray<std::int64_t>> ReadNpy<std::int64_t>(const fs::path&);
template Expected<NpyArray<std::uint8_t>> ReadNpy<std::uint8_t>(const fs::path&);
template Expected<NpyArray<std::uint16_t>> ReadNpy<std::uint16_t>(const fs::path&);
template Expected<NpyArray<bool>> ReadNpy<bool>(const fs::path&);

}  // namespace swan
