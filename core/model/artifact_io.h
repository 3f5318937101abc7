// Helpers shared by the artifact loaders and savers of core/model: JSON metadata files, field
// validation that collects the first error instead of throwing, and PNG frame sequences written
// and read in parallel. Internal to core/model; every failure names the file at fault.
#pragma once

#include <cstdint>
#include <filesystem>
#include <functional>
#include <limits>
#include <nlohmann/json.hpp>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include "core/common/error.h"
#include "core/common/npy.h"
#include "core/common/progress.h"

namespace cv {
class Mat;
}  // namespace cv

namespace swan::internal {

// kCorruptData: "'<file>': <problem>".
Error CorruptFile(const std::filesystem::path& file, std::string_view problem);
// Prepends the file to an error from a validation function and makes it kCorruptData.
Error AsCorrupt(const std::filesystem::path& file, const Error& error);

// kNotFound if `dir` is not an existing directory.
Expected<void> RequireDirectory(const std::filesystem::path& dir);

// Reads and parses a JSON object. kNotFound if missing, kCorruptData if it is not a JSON object.
Expected<nlohmann::json> ReadJsonFile(const std::filesystem::path& file);
// Writes `value` pretty-printed (2-space indent, trailing newline), atomically.
Expected<void> WriteJsonFile(const std::filesystem::path& file, const nlohmann::json& value);

// Reads typed fields of one JSON object. Each getter returns a harmless placeholder after the
// first failure and remembers that failure; Status() reports it. This keeps loaders linear
// without exceptions crossing the API.
class JsonReader {
 public:
  JsonReader(const nlohmann::json& object, std::filesystem::path file)
      : object_(object), file_(std::move(file)) {}

  // Checks the "format" string and that "version" equals `version`.
  void ExpectFormat(std::string_view format, int version);
  // An integer in [min, max].
  int Int(std::string_view key, int min = std::numeric_limits<int>::min(),
          int max = std::numeric_limits<int>::max());
  std::int64_t Int64(std::string_view key, std::int64_t min, std::int64_t max);
  // A finite number in [min, max].
  double Double(std::string_view key, double min = -std::numeric_limits<double>::max(),
                double max = std::numeric_limits<double>::max());
  bool Bool(std::string_view key);
  std::string String(std::string_view key);
  // One of `choices`; returns its index.
  int Choice(std::string_view key, const std::vector<std::string_view>& choices);
  // The raw member; nullptr (and a recorded failure) if it is missing.
  const nlohmann::json* Member(std::string_view key);
  // Records a failure found by the caller.
  void Fail(const std::string& problem);

  [[nodiscard]] bool Ok() const { return !error_; }
  [[nodiscard]] Expected<void> Status() const;
  [[nodiscard]] const std::filesystem::path& File() const { return file_; }

 private:
  const nlohmann::json* Find(std::string_view key);

  const nlohmann::json& object_;
  std::filesystem::path file_;
  std::optional<Error> error_;
};

// Reads an .npy array and checks its shape against `shape`, where -1 matches any extent.
template <typename T>
Expected<NpyArray<T>> ReadNpyShaped(const std::filesystem::path& file,
                                    const std::vector<std::int64_t>& shape);

// kCancelled if `progress` has been cancelled; for the points between the files of an artifact.
Expected<void> CheckCancelled(const Progress& progress);

// Runs `steps` in order, stopping at the first failure; checks for cancellation before each step
// and reports progress (with `message`) after each.
Expected<void> RunSteps(const std::vector<std::function<Expected<void>()>>& steps,
                        const Progress& progress, std::string_view message);

// "000042.png".
std::string FrameFileName(int index);

// Writes frames[i] to dir/FrameFileName(i) as PNG (compression level 1: fast, still lossless),
// in parallel. kCancelled if `progress` is cancelled.
Expected<void> SavePngSequence(const std::vector<cv::Mat>& frames, const std::filesystem::path& dir,
                               const Progress& progress);

// Reads `count` PNGs from dir in parallel, each as 8-bit BGR (`channels` 3) or grayscale
// (`channels` 1), and checks that each is width x height. kNotFound for a missing frame,
// kCorruptData for one that does not decode or has the wrong size, kCancelled if cancelled.
Expected<std::vector<cv::Mat>> LoadPngSequence(const std::filesystem::path& dir, int count,
                                               int width, int height, int channels,
                                               const Progress& progress);

}  // namespace swan::internal
