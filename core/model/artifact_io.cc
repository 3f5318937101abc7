#include "core/model/artifact_io.h"

#include <tbb/blocked_range.h>
#include <tbb/parallel_for.h>

#include <atomic>
#include <cmath>
#include <cstdio>
#include <functional>
#include <opencv2/core.hpp>
#include <opencv2/imgcodecs.hpp>
#include <span>

#include "core/common/atomic_file.h"

namespace swan::internal {
namespace fs = std::filesystem;

namespace {

// Level 1 of zlib's 0-9: several times faster than OpenCV's default 3 on video frames, and the
// files are only slightly larger; the artifact cache favours speed.
constexpr int kPngCompressionLevel = 1;

std::string ShapeString(const std::vector<std::int64_t>& shape, bool wildcard_as_n) {
  std::string text = "(";
  for (std::size_t i = 0; i < shape.size(); ++i) {
    if (i > 0) text += ", ";
    text += (wildcard_as_n && shape[i] < 0) ? "N" : std::to_string(shape[i]);
  }
  if (shape.size() == 1) text += ",";
  return text + ")";
}

Error Cancelled() { return Error{ErrorCode::kCancelled, "cancelled"}; }

// A PNG starts with an 8-byte signature and ends with the empty IEND chunk (length 0, type,
// CRC). Checking both first rejects the common truncated file with a clear message, and before
// libpng, which reports such files on stderr.
bool LooksLikeCompletePng(std::string_view bytes) {
  constexpr std::string_view kSignature("\x89PNG\r\n\x1a\n", 8);
  constexpr std::string_view kTrailer("\0\0\0\0IEND\xae\x42\x60\x82", 12);
  return bytes.size() >= kSignature.size() + kTrailer.size() && bytes.starts_with(kSignature) &&
         bytes.ends_with(kTrailer);
}

// Runs body(i) for i in [0, count) in parallel; stops early when cancelled; returns the error of
// the lowest failing index, so that the reported error does not depend on thread timing.
Expected<void> ParallelFrames(int count, const Progress& progress, std::string_view message,
                              const std::function<Expected<void>(int)>& body) {
  std::vector<std::optional<Error>> errors(static_cast<std::size_t>(count));
  std::atomic<bool> stop{false};
  std::atomic<int> done{0};
  tbb::parallel_for(tbb::blocked_range<int>(0, count, 1), [&](const tbb::blocked_range<int>& r) {
    for (int i = r.begin(); i != r.end(); ++i) {
      if (stop.load(std::memory_order_relaxed)) return;
      if (progress.IsCancelled()) {
        stop = true;
        return;
      }
      if (auto result = body(i); !result) {
        errors[static_cast<std::size_t>(i)] = result.error();
        stop = true;
        return;
      }
      progress.Report(static_cast<double>(++done) / count, message);
    }
  });
  for (auto& error : errors) {
    if (error) return tl::unexpected(std::move(*error));
  }
  if (stop || progress.IsCancelled()) return tl::unexpected(Cancelled());
  return {};
}

}  // namespace

Error CorruptFile(const fs::path& file, std::string_view problem) {
  return Error{ErrorCode::kCorruptData, "'" + file.string() + "': " + std::string(problem)};
}

Error AsCorrupt(const fs::path& file, const Error& error) {
  return CorruptFile(file, error.message);
}

Expected<void> RequireDirectory(const fs::path& dir) {
  std::error_code ec;
  if (!fs::is_directory(dir, ec)) {
    return MakeError(ErrorCode::kNotFound,
                     "artifact directory '" + dir.string() + "' does not exist");
  }
  return {};
}

Expected<nlohmann::json> ReadJsonFile(const fs::path& file) {
  auto text = ReadFileToString(file);
  if (!text) return tl::unexpected(text.error());
  nlohmann::json value = nlohmann::json::parse(*text, nullptr, /*allow_exceptions=*/false);
  if (value.is_discarded()) return tl::unexpected(CorruptFile(file, "is not valid JSON"));
  if (!value.is_object()) return tl::unexpected(CorruptFile(file, "is not a JSON object"));
  return value;
}

Expected<void> WriteJsonFile(const fs::path& file, const nlohmann::json& value) {
  std::string text;
  try {
    text = value.dump(2) + "\n";
  } catch (const nlohmann::json::exception& e) {
    return MakeError(ErrorCode::kInternal,
                     "cannot serialise '" + file.string() + "': " + std::string(e.what()));
  }
  return WriteFileAtomic(file, text);
}

const nlohmann::json* JsonReader::Find(std::string_view key) {
  if (error_) return nullptr;
  const auto it = object_.find(std::string(key));
  if (it == object_.end()) {
    Fail("field '" + std::string(key) + "' is missing");
    return nullptr;
  }
  return &*it;
}

void JsonReader::Fail(const std::string& problem) {
  if (!error_) error_ = CorruptFile(file_, problem);
}

Expected<void> JsonReader::Status() const {
  if (error_) return tl::unexpected(*error_);
  return {};
}

void JsonReader::ExpectFormat(std::string_view format, int version) {
  const std::string found = String("format");
  if (Ok() && found != format) {
    Fail("format is '" + found + "' but '" + std::string(format) + "' was expected");
  }
  const int found_version = Int("version");
  if (Ok() && found_version != version) {
    Fail("format version " + std::to_string(found_version) + " is not supported (expected " +
         std::to_string(version) + ")");
  }
}

std::int64_t JsonReader::Int64(std::string_view key, std::int64_t min, std::int64_t max) {
  const nlohmann::json* value = Find(key);
  if (!value) return min;
  if (!value->is_number_integer()) {
    Fail("field '" + std::string(key) + "' is not an integer");
    return min;
  }
  // Unsigned JSON integers above int64's range are rejected by the range check below.
  const bool too_big = value->is_number_unsigned() &&
                       value->get<std::uint64_t>() >
                           static_cast<std::uint64_t>(std::numeric_limits<std::int64_t>::max());
  const std::int64_t v = too_big ? max : value->get<std::int64_t>();
  if (too_big || v < min || v > max) {
    Fail("field '" + std::string(key) + "' is " + value->dump() + ", outside [" +
         std::to_string(min) + ", " + std::to_string(max) + "]");
    return min;
  }
  return v;
}

int JsonReader::Int(std::string_view key, int min, int max) {
  return static_cast<int>(Int64(key, min, max));
}

double JsonReader::Double(std::string_view key, double min, double max) {
  const nlohmann::json* value = Find(key);
  if (!value) return min;
  if (!value->is_number()) {
    Fail("field '" + std::string(key) + "' is not a number");
    return min;
  }
  const double v = value->get<double>();
  if (!std::isfinite(v) || v < min || v > max) {
    Fail("field '" + std::string(key) + "' is " + value->dump() + ", outside [" +
         nlohmann::json(min).dump() + ", " + nlohmann::json(max).dump() + "]");
    return min;
  }
  return v;
}

bool JsonReader::Bool(std::string_view key) {
  const nlohmann::json* value = Find(key);
  if (!value) return false;
  if (!value->is_boolean()) {
    Fail("field '" + std::string(key) + "' is not true or false");
    return false;
  }
  return value->get<bool>();
}

std::string JsonReader::String(std::string_view key) {
  const nlohmann::json* value = Find(key);
  if (!value) return {};
  if (!value->is_string()) {
    Fail("field '" + std::string(key) + "' is not a string");
    return {};
  }
  return value->get<std::string>();
}

int JsonReader::Choice(std::string_view key, const std::vector<std::string_view>& choices) {
  const std::string value = String(key);
  if (!Ok()) return 0;
  for (std::size_t i = 0; i < choices.size(); ++i) {
    if (choices[i] == value) return static_cast<int>(i);
  }
  std::string allowed;
  for (const auto choice : choices)
    allowed += (allowed.empty() ? "'" : ", '") + std::string(choice) + "'";
  Fail("field '" + std::string(key) + "' is '" + value + "', not one of " + allowed);
  return 0;
}

const nlohmann::json* JsonReader::Member(std::string_view key) { return Find(key); }

template <typename T>
Expected<NpyArray<T>> ReadNpyShaped(const fs::path& file, const std::vector<std::int64_t>& shape) {
  auto array = ReadNpy<T>(file);
  if (!array) return array;
  bool matches = array->shape.size() == shape.size();
  for (std::size_t i = 0; matches && i < shape.size(); ++i) {
    matches = shape[i] < 0 || shape[i] == array->shape[i];
  }
  if (!matches) {
    return tl::unexpected(CorruptFile(file, "has shape " + ShapeString(array->shape, false) +
                                                " but shape " + ShapeString(shape, true) +
                                                " was expected"));
  }
  return array;
}

template Expected<NpyArray<float>> ReadNpyShaped<float>(const fs::path&,
                                                        const std::vector<std::int64_t>&);
template Expected<NpyArray<double>> ReadNpyShaped<double>(const fs::path&,
                                                          const std::vector<std::int64_t>&);
template Expected<NpyArray<std::int32_t>> ReadNpyShaped<std::int32_t>(
    const fs::path&, const std::vector<std::int64_t>&);
template Expected<NpyArray<std::int64_t>> ReadNpyShaped<std::int64_t>(
    const fs::path&, const std::vector<std::int64_t>&);
template Expected<NpyArray<std::uint8_t>> ReadNpyShaped<std::uint8_t>(
    const fs::path&, const std::vector<std::int64_t>&);

Expected<void> CheckCancelled(const Progress& progress) {
  if (progress.IsCancelled()) return tl::unexpected(Cancelled());
  return {};
}

Expected<void> RunSteps(const std::vector<std::function<Expected<void>()>>& steps,
                        const Progress& progress, std::string_view message) {
  for (std::size_t i = 0; i < steps.size(); ++i) {
    if (auto ok = CheckCancelled(progress); !ok) return ok;
    if (auto ok = steps[i](); !ok) return ok;
    progress.Report(static_cast<double>(i + 1) / static_cast<double>(steps.size()), message);
  }
  return {};
}

std::string FrameFileName(int index) {
  char name[32];
  std::snprintf(name, sizeof(name), "%06d.png", index);
  return name;
}

Expected<void> SavePngSequence(const std::vector<cv::Mat>& frames, const fs::path& dir,
                               const Progress& progress) {
  std::error_code ec;
  fs::create_directories(dir, ec);
  if (ec) {
    return MakeError(ErrorCode::kIo,
                     "cannot create directory '" + dir.string() + "': " + ec.message());
  }
  const std::vector<int> params = {cv::IMWRITE_PNG_COMPRESSION, kPngCompressionLevel};
  return ParallelFrames(
      static_cast<int>(frames.size()), progress, "writing frames", [&](int i) -> Expected<void> {
        const fs::path file = dir / FrameFileName(i);
        std::vector<std::uint8_t> png;
        try {
          if (!cv::imencode(".png", frames[static_cast<std::size_t>(i)], png, params)) {
            return MakeError(ErrorCode::kIo, "cannot encode '" + file.string() + "' as PNG");
          }
        } catch (const cv::Exception& e) {
          return MakeError(ErrorCode::kIo,
                           "cannot encode '" + file.string() + "' as PNG: " + e.what());
        }
        return WriteFileAtomic(file, std::as_bytes(std::span(png)));
      });
}

Expected<std::vector<cv::Mat>> LoadPngSequence(const fs::path& dir, int count, int width,
                                               int height, int channels, const Progress& progress) {
  if (auto ok = RequireDirectory(dir); !ok) return tl::unexpected(ok.error());
  const int flags = channels == 1 ? cv::IMREAD_GRAYSCALE : cv::IMREAD_COLOR;
  std::vector<cv::Mat> frames(static_cast<std::size_t>(count));
  auto loaded = ParallelFrames(count, progress, "reading frames", [&](int i) -> Expected<void> {
    const fs::path file = dir / FrameFileName(i);
    auto bytes = ReadFileToString(file);
    if (!bytes) return tl::unexpected(bytes.error());
    if (!LooksLikeCompletePng(*bytes)) {
      return tl::unexpected(CorruptFile(file, "is truncated or not a PNG file"));
    }
    cv::Mat image;
    try {
      const cv::Mat buffer(1, static_cast<int>(bytes->size()), CV_8UC1, bytes->data());
      image = cv::imdecode(buffer, flags);
    } catch (const cv::Exception& e) {
      return tl::unexpected(CorruptFile(file, std::string("cannot be decoded: ") + e.what()));
    }
    if (image.empty()) return tl::unexpected(CorruptFile(file, "is not a readable image"));
    if (image.cols != width || image.rows != height) {
      return tl::unexpected(CorruptFile(file, "is " + std::to_string(image.cols) + "x" +
                                                  std::to_string(image.rows) + " pixels but " +
                                                  std::to_string(width) + "x" +
                                                  std::to_string(height) + " was expected"));
    }
    frames[static_cast<std::size_t>(i)] = std::move(image);
    return {};
  });
  if (!loaded) return tl::unexpected(loaded.error());
  return frames;
}

}  // namespace swan::internal
