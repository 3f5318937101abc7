// NumPy `.npy` arrays: the format SWAN uses for numeric artifact data, so that users can open
// tracks, trajectories and LED programs with `numpy.load`.
//
// Supported: little-endian, C (row-major) order, dtypes float32 '<f4', float64 '<f8', int32 '<i4',
// int64 '<i8', uint8 '|u1', uint16 '<u2' and bool '|b1'. Reading accepts format versions 1.0, 2.0
// and 3.0 (whose header is UTF-8 but otherwise identical); writing produces 1.0, or 2.0 when the
// header is longer than version 1.0's 16-bit length field allows. Headers are padded with spaces
// to a multiple of 64 bytes, as numpy itself does.
//
// A 0-d array has an empty shape and exactly one element; an empty array has a zero in its shape
// and no elements.
#pragma once

#include <cstdint>
#include <filesystem>
#include <string>
#include <string_view>
#include <vector>

#include "core/common/error.h"

namespace swan {

// An n-dimensional array in C order: element (i0, i1, ..., ik) lives at
// data[((i0 * shape[1] + i1) * shape[2] + ...) + ik]. Invariant for valid arrays:
// data.size() == product of shape (1 for a 0-d array), every extent >= 0.
template <typename T>
struct NpyArray {
  std::vector<std::int64_t> shape;
  std::vector<T> data;
};

// The numpy descr string written for T, e.g. "<f8" for double; "|b1" for bool.
template <typename T>
std::string_view NpyDtype();

// The number of elements a shape holds (1 for the 0-d shape); -1 if an extent is negative or the
// product overflows int64.
std::int64_t NpyElementCount(const std::vector<std::int64_t>& shape);

// Writes `array` to `path` atomically (temporary file + rename; see atomic_file.h), creating
// missing parent directories. kInvalidArgument if data.size() does not match the shape, kIo if
// the file cannot be written.
template <typename T>
Expected<void> WriteNpy(const std::filesystem::path& path, const NpyArray<T>& array);

// Reads an array of element type T. Errors: kNotFound if the file does not exist, kIo if it
// cannot be read, kCorruptData (message names the file and the fault) for a bad magic string, a
// malformed header, a dtype other than T's (both named), Fortran order, a negative or overflowing
// shape, or a data section shorter or longer than the shape requires.
template <typename T>
Expected<NpyArray<T>> ReadNpy(const std::filesystem::path& path);

extern template std::string_view NpyDtype<float>();
extern template std::string_view NpyDtype<double>();
extern template std::string_view NpyDtype<std::int32_t>();
extern template std::string_view NpyDtype<std::int64_t>();
extern template std::string_view NpyDtype<std::uint8_t>();
extern template std::string_view NpyDtype<std::uint16_t>();
extern template std::string_view NpyDtype<bool>();

extern template Expected<void> WriteNpy(const std::filesystem::path&, const NpyArray<float>&);
extern template Expected<void> WriteNpy(const std::filesystem::path&, const NpyArray<double>&);
extern template Expected<void> WriteNpy(const std::filesystem::path&,
                                        const NpyArray<std::int32_t>&);
extern template Expected<void> WriteNpy(const std::filesystem::path&,
                                        const NpyArray<std::int64_t>&);
extern template Expected<void> WriteNpy(const std::filesystem::path&,
                                        const NpyArray<std::uint8_t>&);
extern template Expected<void> WriteNpy(const std::filesystem::path&,
                                        const NpyArray<std::uint16_t>&);
extern template Expected<void> WriteNpy(const std::filesystem::path&, const NpyArray<bool>&);

extern template Expected<NpyArray<float>> ReadNpy<float>(const std::filesystem::path&);
extern template Expected<NpyArray<double>> ReadNpy<double>(const std::filesystem::path&);
extern template Expected<NpyArray<std::int32_t>> ReadNpy<std::int32_t>(
    const std::filesystem::path&);
extern template Expected<NpyArray<std::int64_t>> ReadNpy<std::int64_t>(
    const std::filesystem::path&);
extern template Expected<NpyArray<std::uint8_t>> ReadNpy<std::uint8_t>(
    const std::filesystem::path&);
extern template Expected<NpyArray<std::uint16_t>> ReadNpy<std::uint16_t>(
    const std::filesystem::path&);
extern template Expected<NpyArray<bool>> ReadNpy<bool>(const std::filesystem::path&);

}  // namespace swan
