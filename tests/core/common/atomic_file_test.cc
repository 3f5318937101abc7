#include "core/common/atomic_file.h"

#include <gtest/gtest.h>
#include <sys/wait.h>
#include <unistd.h>

#include <csignal>
#include <filesystem>
#include <string>

#include "tests/support/temp_dir.h"

namespace swan {
namespace {

namespace fs = std::filesystem;

TEST(WriteFileAtomic, WritesTheWholeContentAndLeavesNoTemporaryFile) {
  testing::TempDir dir;
  const fs::path file = dir / "sub/out.txt";
  ASSERT_TRUE(WriteFileAtomic(file, std::string_view("hello")));
  auto text = ReadFileToString(file);
  ASSERT_TRUE(text);
  EXPECT_EQ(*text, "hello");
  int entries = 0;
  for ([[maybe_unused]] const auto& e : fs::directory_iterator(file.parent_path())) ++entries;
  EXPECT_EQ(entries, 1);
}

TEST(WriteStagedFile, WritesTheContentInPlaceCreatingParentFolders) {
  testing::TempDir dir;
  const fs::path file = dir / "staging/csv/drone_0000.csv";
  ASSERT_TRUE(WriteStagedFile(file, "t_s,x_m\n0,1\n"));
  EXPECT_EQ(*ReadFileToString(file), "t_s,x_m\n0,1\n");
  int entries = 0;
  for ([[maybe_unused]] const auto& e : fs::directory_iterator(file.parent_path())) ++entries;
  EXPECT_EQ(entries, 1);
}

TEST(WriteStagedFile, AFolderInTheWayIsAnIoErrorNamingThePath) {
  testing::TempDir dir;
  fs::create_directories(dir / "taken");
  auto result = WriteStagedFile(dir / "taken", "x");
  ASSERT_FALSE(result);
  EXPECT_EQ(result.error().code, ErrorCode::kIo);
  EXPECT_NE(result.error().message.find("taken"), std::string::npos) << result.error().message;
}

TEST(WriteFileAtomic, AnAbandonedWriteLeavesThePreviousFileUntouched) {
  testing::TempDir dir;
  const fs::path file = dir / "out.txt";
  ASSERT_TRUE(WriteFileAtomic(file, std::string_view("old")));
  auto result = WriteFileAtomicWith(file, [](std::FILE* f) -> Expected<void> {
    std::fputs("partial", f);
    return MakeError(ErrorCode::kIo, "simulated failure");
  });
  ASSERT_FALSE(result);
  EXPECT_EQ(*ReadFileToString(file), "old");
  int entries = 0;
  for ([[maybe_unused]] const auto& e : fs::directory_iterator(dir.Path())) ++entries;
  EXPECT_EQ(entries, 1) << "the temporary file must be removed";
}

TEST(WriteFileAtomic, AProcessKilledMidWriteLeavesThePreviousFileIntact) {
  testing::TempDir dir;
  const fs::path file = dir / "out.bin";
  const std::string old_content(1000, 'a');
  ASSERT_TRUE(WriteFileAtomic(file, std::string_view(old_content)));
  const pid_t child = ::fork();
  ASSERT_GE(child, 0);
  if (child == 0) {
    (void)WriteFileAtomicWith(file, [](std::FILE* f) -> Expected<void> {
      const std::string chunk(1 << 20, 'b');
      std::fwrite(chunk.data(), 1, chunk.size(), f);
      std::fflush(f);
      std::raise(SIGKILL);  // killed half-way through writing
      return {};
    });
    ::_exit(0);
  }
  int status = 0;
  ASSERT_EQ(::waitpid(child, &status, 0), child);
  ASSERT_TRUE(WIFSIGNALED(status));
  EXPECT_EQ(*ReadFileToString(file), old_content);
}

TEST(ReadFileToString, AMissingFileIsNotFoundAndNamesThePath) {
  auto text = ReadFileToString("/nonexistent/swan/file.json");
  ASSERT_FALSE(text);
  EXPECT_EQ(text.error().code, ErrorCode::kNotFound);
  EXPECT_NE(text.error().message.find("/nonexistent/swan/file.json"), std::string::npos);
}

}  // namespace
}  // namespace swan
