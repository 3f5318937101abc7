#include "core/common/hash.h"

#include <gtest/gtest.h>

#include "core/common/atomic_file.h"
#include "tests/support/temp_dir.h"

namespace swan {
namespace {

TEST(Hasher, GivesA128BitHexDigestThatDependsOnEveryByte) {
  const std::string a = HashText("swan");
  EXPECT_EQ(a.size(), 32u);
  EXPECT_EQ(a, HashText("swan"));
  EXPECT_NE(a, HashText("swam"));
  EXPECT_NE(a, HashText("swan "));
}

TEST(Hasher, StreamingEqualsOneShot) {
  EXPECT_EQ(Hasher().Update("dro").Update("ne").HexDigest(), HashText("drone"));
}

TEST(Hasher, LengthPrefixedFieldsDoNotCollideAcrossBoundaries) {
  EXPECT_NE(Hasher().UpdateField("ab").UpdateField("c").HexDigest(),
            Hasher().UpdateField("a").UpdateField("bc").HexDigest());
}

TEST(HashFile, MatchesTheHashOfTheFileContent) {
  testing::TempDir dir;
  const std::string content(3'000'000, 'x');  // larger than the 1 MiB read buffer
  ASSERT_TRUE(WriteFileAtomic(dir / "f", std::string_view(content)));
  auto h = HashFile(dir / "f");
  ASSERT_TRUE(h);
  EXPECT_EQ(*h, HashText(content));
  EXPECT_FALSE(HashFile(dir / "missing"));
}

}  // namespace
}  // namespace swan
