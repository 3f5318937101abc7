// Helpers for the core/model tests: damaging artifact files and checking the resulting errors.
#pragma once

#include <gtest/gtest.h>

#include <filesystem>
#include <string>
#include <string_view>

#include "core/common/error.h"

namespace swan::testing {

// Cuts `file` down to its first `keep_fraction` of bytes (at least one byte is removed).
inline void TruncateFile(const std::filesystem::path& file, double keep_fraction) {
  const auto size = std::filesystem::file_size(file);
  const auto keep = static_cast<std::uintmax_t>(static_cast<double>(size) * keep_fraction);
  std::filesystem::resize_file(file, keep < size ? keep : size - 1);
}

// Succeeds if `result` failed with `code` and a message mentioning `needle` (a file name).
template <typename T>
::testing::AssertionResult FailsWith(const Expected<T>& result, ErrorCode code,
                                     std::string_view needle) {
  if (result) return ::testing::AssertionFailure() << "the call succeeded";
  if (result.error().code != code) {
    return ::testing::AssertionFailure()
           << "error code " << ErrorCodeName(result.error().code) << " instead of "
           << ErrorCodeName(code) << ": " << result.error().message;
  }
  if (result.error().message.find(needle) == std::string::npos) {
    return ::testing::AssertionFailure()
           << "the message does not mention '" << needle << "': " << result.error().message;
  }
  return ::testing::AssertionSuccess();
}

template <typename T>
::testing::AssertionResult IsCorruptNaming(const Expected<T>& result, std::string_view file) {
  return FailsWith(result, ErrorCode::kCorruptData, file);
}

}  // namespace swan::testing
