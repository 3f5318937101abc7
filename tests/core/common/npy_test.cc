#include "core/common/npy.h"

#include <gtest/gtest.h>

#include <cstdint>
#include <filesystem>
#include <limits>
#include <string>

#include "core/common/atomic_file.h"
#include "tests/support/temp_dir.h"

namespace swan {
namespace {

namespace fs = std::filesystem;

// numpy aligns the start of the data to this many bytes.
constexpr std::size_t kNumpyAlignment = 64;

template <typename T>
void ExpectRoundTrip(const fs::path& file, const NpyArray<T>& array) {
  ASSERT_TRUE(WriteNpy(file, array)) << file;
  auto read = ReadNpy<T>(file);
  ASSERT_TRUE(read) << read.error().message;
  EXPECT_EQ(read->shape, array.shape);
  EXPECT_EQ(read->data, array.data);
}

// The bytes numpy writes for an array with this header dict: magic, version 1.0, little-endian
// header length, the dict padded with spaces and ended by '\n' to a multiple of 64 bytes.
std::string NumpyFileBytes(const std::string& dict, const std::string& data) {
  std::string header = dict;
  const std::size_t preamble = 10;
  while ((preamble + header.size() + 1) % kNumpyAlignment != 0) header.push_back(' ');
  header.push_back('\n');
  std::string bytes = "\x93NUMPY";
  bytes.push_back('\x01');
  bytes.push_back('\x00');
  bytes.push_back(static_cast<char>(header.size() & 0xFF));
  bytes.push_back(static_cast<char>(header.size() >> 8));
  return bytes + header + data;
}

TEST(Npy, RoundTripsEveryDtype) {
  testing::TempDir dir;
  ExpectRoundTrip(dir / "f4.npy", NpyArray<float>{{2, 2}, {1.5F, -2.0F, 3.25F, 1e-30F}});
  ExpectRoundTrip(dir / "f8.npy",
                  NpyArray<double>{{3}, {0.1, -1e300, std::numeric_limits<double>::denorm_min()}});
  ExpectRoundTrip(dir / "i4.npy", NpyArray<std::int32_t>{{1, 3}, {-7, 0, 2147483647}});
  ExpectRoundTrip(dir / "i8.npy", NpyArray<std::int64_t>{{2}, {-(std::int64_t{1} << 62), 5}});
  ExpectRoundTrip(dir / "u1.npy", NpyArray<std::uint8_t>{{2, 3}, {0, 1, 2, 127, 128, 255}});
  ExpectRoundTrip(dir / "u2.npy", NpyArray<std::uint16_t>{{2}, {0, 65535}});
  ExpectRoundTrip(dir / "b1.npy", NpyArray<bool>{{4}, {true, false, false, true}});
}

TEST(Npy, RoundTripsZeroDimensionalAndEmptyArrays) {
  testing::TempDir dir;
  ExpectRoundTrip(dir / "scalar.npy", NpyArray<double>{{}, {42.0}});
  ExpectRoundTrip(dir / "scalar_bool.npy", NpyArray<bool>{{}, {true}});
  ExpectRoundTrip(dir / "empty.npy", NpyArray<float>{{0}, {}});
  ExpectRoundTrip(dir / "empty2d.npy", NpyArray<std::int32_t>{{0, 3}, {}});
  ExpectRoundTrip(dir / "empty_rows.npy", NpyArray<std::uint8_t>{{4, 0}, {}});
}

TEST(Npy, WritesAHeaderAlignedTo64BytesThatNumpyCanParse) {
  testing::TempDir dir;
  ASSERT_TRUE(WriteNpy(dir / "a.npy", NpyArray<double>{{2, 3}, {1, 2, 3, 4, 5, 6}}));
  auto bytes = ReadFileToString(dir / "a.npy");
  ASSERT_TRUE(bytes);
  const std::string expected_dict = "{'descr': '<f8', 'fortran_order': False, 'shape': (2, 3), }";
  EXPECT_EQ(*bytes, NumpyFileBytes(expected_dict, bytes->substr(bytes->size() - 48)));
  EXPECT_EQ((bytes->size() - 48) % kNumpyAlignment, 0U);
}

TEST(Npy, ReadsAFileAsNumpyWritesIt) {
  testing::TempDir dir;
  const double values[] = {1.0, 2.5, -3.0, 4.0, 0.0, 6.125};
  const std::string data(reinterpret_cast<const char*>(values), sizeof(values));
  const std::string bytes =
      NumpyFileBytes("{'descr': '<f8', 'fortran_order': False, 'shape': (2, 3), }", data);
  ASSERT_EQ((bytes.size() - data.size()) % kNumpyAlignment, 0U);
  ASSERT_TRUE(WriteFileAtomic(dir / "numpy.npy", bytes));
  auto array = ReadNpy<double>(dir / "numpy.npy");
  ASSERT_TRUE(array) << array.error().message;
  EXPECT_EQ(array->shape, (std::vector<std::int64_t>{2, 3}));
  EXPECT_EQ(array->data, std::vector<double>(std::begin(values), std::end(values)));
}

TEST(Npy, ReadsVersionTwoHeadersAndOneDimensionalTuples) {
  testing::TempDir dir;
  std::string dict = "{\"descr\": \"<i4\", \"shape\": (2,), \"fortran_order\": False}";
  while ((12 + dict.size() + 1) % kNumpyAlignment != 0) dict.push_back(' ');
  dict.push_back('\n');
  std::string bytes = "\x93NUMPY";
  bytes += std::string("\x02\x00", 2);
  const auto n = static_cast<std::uint32_t>(dict.size());
  for (int i = 0; i < 4; ++i) bytes.push_back(static_cast<char>((n >> (8 * i)) & 0xFF));
  const std::int32_t values[] = {7, -9};
  bytes += dict + std::string(reinterpret_cast<const char*>(values), sizeof(values));
  ASSERT_TRUE(WriteFileAtomic(dir / "v2.npy", bytes));
  auto array = ReadNpy<std::int32_t>(dir / "v2.npy");
  ASSERT_TRUE(array) << array.error().message;
  EXPECT_EQ(array->shape, (std::vector<std::int64_t>{2}));
  EXPECT_EQ(array->data, (std::vector<std::int32_t>{7, -9}));
}

TEST(Npy, WritesVersionTwoWhenTheHeaderOutgrowsVersionOne) {
  testing::TempDir dir;
  // Each extent of 1 adds "1, " to the header: 30000 of them exceed version 1.0's 64 KiB.
  constexpr std::size_t kManyDimensions = 30000;
  const NpyArray<std::uint8_t> array{std::vector<std::int64_t>(kManyDimensions, 1), {7}};
  ASSERT_TRUE(WriteNpy(dir / "wide.npy", array));
  auto bytes = ReadFileToString(dir / "wide.npy");
  ASSERT_TRUE(bytes);
  EXPECT_EQ((*bytes)[6], '\x02');
  EXPECT_EQ((bytes->size() - 1) % kNumpyAlignment, 0U);
  auto read = ReadNpy<std::uint8_t>(dir / "wide.npy");
  ASSERT_TRUE(read) << read.error().message;
  EXPECT_EQ(read->shape, array.shape);
  EXPECT_EQ(read->data, array.data);
}

TEST(Npy, RejectsATruncatedFile) {
  testing::TempDir dir;
  ASSERT_TRUE(WriteNpy(dir / "a.npy", NpyArray<float>{{10}, std::vector<float>(10, 1.0F)}));
  auto bytes = ReadFileToString(dir / "a.npy");
  ASSERT_TRUE(bytes);
  ASSERT_TRUE(
      WriteFileAtomic(dir / "a.npy", std::string_view(*bytes).substr(0, bytes->size() - 3)));
  auto array = ReadNpy<float>(dir / "a.npy");
  ASSERT_FALSE(array);
  EXPECT_EQ(array.error().code, ErrorCode::kCorruptData);
  EXPECT_NE(array.error().message.find("a.npy"), std::string::npos) << array.error().message;
  EXPECT_NE(array.error().message.find("truncated"), std::string::npos) << array.error().message;

  ASSERT_TRUE(WriteFileAtomic(dir / "a.npy", std::string_view(*bytes).substr(0, 20)));
  array = ReadNpy<float>(dir / "a.npy");
  ASSERT_FALSE(array);
  EXPECT_EQ(array.error().code, ErrorCode::kCorruptData);
}

TEST(Npy, RejectsAWrongDtypeNamingBothDtypes) {
  testing::TempDir dir;
  ASSERT_TRUE(WriteNpy(dir / "a.npy", NpyArray<std::int32_t>{{2}, {1, 2}}));
  auto array = ReadNpy<double>(dir / "a.npy");
  ASSERT_FALSE(array);
  EXPECT_EQ(array.error().code, ErrorCode::kCorruptData);
  EXPECT_NE(array.error().message.find("'<i4'"), std::string::npos) << array.error().message;
  EXPECT_NE(array.error().message.find("'<f8'"), std::string::npos) << array.error().message;
  EXPECT_NE(array.error().message.find("a.npy"), std::string::npos) << array.error().message;
}

TEST(Npy, RejectsBadMagicFortranOrderAndMalformedHeaders) {
  testing::TempDir dir;
  const std::string data(8, '\0');
  const struct {
    const char* name;
    std::string bytes;
  } cases[] = {
      {"magic.npy", "NOTNUMPY" + data},
      {"fortran.npy",
       NumpyFileBytes("{'descr': '<f8', 'fortran_order': True, 'shape': (1,), }", data)},
      {"unclosed.npy",
       NumpyFileBytes("{'descr': '<f8', 'fortran_order': False, 'shape': (1,", data)},
      {"missing_key.npy", NumpyFileBytes("{'descr': '<f8', 'shape': (1,), }", data)},
      {"negative.npy",
       NumpyFileBytes("{'descr': '<f8', 'fortran_order': False, 'shape': (-1,), }", data)},
      {"big_endian.npy",
       NumpyFileBytes("{'descr': '>f8', 'fortran_order': False, 'shape': (1,), }", data)},
      {"extra_data.npy",
       NumpyFileBytes("{'descr': '<f8', 'fortran_order': False, 'shape': (1,), }", data + "x")},
  };
  for (const auto& c : cases) {
    ASSERT_TRUE(WriteFileAtomic(dir / c.name, c.bytes));
    auto array = ReadNpy<double>(dir / c.name);
    ASSERT_FALSE(array) << c.name;
    EXPECT_EQ(array.error().code, ErrorCode::kCorruptData) << c.name;
    EXPECT_NE(array.error().message.find(c.name), std::string::npos) << array.error().message;
  }
}

TEST(Npy, ReportsAMissingFileAsNotFound) {
  testing::TempDir dir;
  auto array = ReadNpy<double>(dir / "absent.npy");
  ASSERT_FALSE(array);
  EXPECT_EQ(array.error().code, ErrorCode::kNotFound);
}

TEST(Npy, RefusesToWriteDataThatDoesNotMatchTheShape) {
  testing::TempDir dir;
  auto written = WriteNpy(dir / "a.npy", NpyArray<double>{{2, 2}, {1.0, 2.0, 3.0}});
  ASSERT_FALSE(written);
  EXPECT_EQ(written.error().code, ErrorCode::kInvalidArgument);
  EXPECT_FALSE(fs::exists(dir / "a.npy"));
}

TEST(Npy, CountsElementsOfShapes) {
  EXPECT_EQ(NpyElementCount({}), 1);
  EXPECT_EQ(NpyElementCount({0, 5}), 0);
  EXPECT_EQ(NpyElementCount({2, 3, 4}), 24);
  EXPECT_EQ(NpyElementCount({-1}), -1);
  EXPECT_EQ(NpyElementCount({std::int64_t{1} << 40, std::int64_t{1} << 40}), -1);
}

}  // namespace
}  // namespace swan
