#include "core/export/zip.h"

#include <gtest/gtest.h>

namespace swan::export_ {
namespace {

std::span<const std::uint8_t> Bytes(const std::string& s) {
  return {reinterpret_cast<const std::uint8_t*>(s.data()), s.size()};
}

TEST(ZipTest, StoredAndDeflatedArchivesRoundTrip) {
  const std::vector<ZipEntry> entries = {{"show.json", std::string(5000, 'a') + "{}"},
                                         {"drones/drone_01/lights.json", "x"},
                                         {"empty", ""}};
  for (bool deflate : {false, true}) {
    auto zip = WriteZip(entries, deflate);
    ASSERT_TRUE(zip);
    EXPECT_EQ(zip->substr(0, 4), std::string("PK\x03\x04", 4));
    auto back = ReadZip(Bytes(*zip));
    ASSERT_TRUE(back) << back.error().message;
    ASSERT_EQ(back->size(), entries.size());
    for (std::size_t i = 0; i < entries.size(); ++i) {
      EXPECT_EQ((*back)[i].name, entries[i].name);
      EXPECT_EQ((*back)[i].data, entries[i].data);
    }
    if (deflate) {
      EXPECT_LT(zip->size(), 1000u);
    }
  }
}

TEST(ZipTest, TheSameEntriesGiveTheSameBytes) {
  const std::vector<ZipEntry> entries = {{"show.json", "{\"version\":1}"}};
  EXPECT_EQ(*WriteZip(entries), *WriteZip(entries));
}

TEST(ZipTest, ACorruptedEntryFailsItsCrc) {
  auto zip = WriteZip({{"show.json", "{\"version\": 1}"}}, false);
  ASSERT_TRUE(zip);
  std::string bad = *zip;
  bad[30 + 9 + 3] ^= 0x01;  // a byte of the stored data after the local header and name
  auto back = ReadZip(Bytes(bad));
  ASSERT_FALSE(back);
  EXPECT_EQ(back.error().code, ErrorCode::kCorruptData);
  EXPECT_FALSE(ReadZip(Bytes(zip->substr(0, zip->size() - 5))));
}

}  // namespace
}  // namespace swan::export_
