#include "core/video/video_import.h"

#include <gtest/gtest.h>

#include <fstream>

#include "core/common/atomic_file.h"
#include "core/media/video_writer.h"
#include "tests/support/temp_dir.h"

namespace swan::video {
namespace {

constexpr int kWidth = 64;
constexpr int kHeight = 48;
constexpr int kFrames = 30;
constexpr double kFps = 30.0;

std::filesystem::path WriteClip(const swan::testing::TempDir& dir) {
  const auto path = dir / "clip.mp4";
  media::VideoWriter writer;
  EXPECT_TRUE(writer.Open(path, kWidth, kHeight, kFps));
  for (int i = 0; i < kFrames; ++i) {
    EXPECT_TRUE(writer.Write(cv::Mat(kHeight, kWidth, CV_8UC3, cv::Scalar(8 * i, 60, 120))));
  }
  EXPECT_TRUE(writer.Close());
  return path;
}

TEST(ImportVideo, TrimsResamplesAndResizes) {
  swan::testing::TempDir dir;
  const auto clip = WriteClip(dir);
  ImportParams params;
  params.start_s = 0.2;
  params.duration_s = 0.5;
  params.fps = 10.0;
  params.width = 32;
  auto video = ImportVideo(clip, params);
  ASSERT_TRUE(video) << video.error().message;
  EXPECT_EQ(video->FrameCount(), 5);
  EXPECT_EQ(video->Fps(), 10.0);
  EXPECT_EQ(video->Width(), 32);
  EXPECT_EQ(video->Height(), 24);
}

TEST(ImportVideo, KeepsTheFileAsItIsByDefault) {
  swan::testing::TempDir dir;
  auto video = ImportVideo(WriteClip(dir), ImportParams{});
  ASSERT_TRUE(video) << video.error().message;
  EXPECT_EQ(video->FrameCount(), kFrames);
  EXPECT_EQ(video->Width(), kWidth);
}

TEST(ImportVideo, AClipOverTheLimitsSaysWhichOptionToChange) {
  swan::testing::TempDir dir;
  ImportParams params;
  params.max_frames = 10;
  auto video = ImportVideo(WriteClip(dir), params);
  ASSERT_FALSE(video);
  EXPECT_EQ(video.error().code, ErrorCode::kInvalidParams);
  EXPECT_NE(video.error().message.find("video.import_max_frames"), std::string::npos);
}

TEST(ImportVideo, TruncatedEmptyOrNonVideoFilesAreRejectedNamingTheFile) {
  swan::testing::TempDir dir;
  const auto clip = WriteClip(dir);
  const auto truncated = dir / "truncated.mp4";
  std::filesystem::copy_file(clip, truncated);
  std::filesystem::resize_file(truncated, std::filesystem::file_size(clip) / 2);
  ASSERT_TRUE(WriteFileAtomic(dir / "empty.mp4", std::string_view()));
  ASSERT_TRUE(WriteFileAtomic(dir / "notes.mp4", std::string_view("not a video at all")));
  for (const char* name : {"truncated.mp4", "empty.mp4", "notes.mp4"}) {
    auto video = ImportVideo(dir / name, ImportParams{});
    ASSERT_FALSE(video) << name;
    EXPECT_NE(video.error().message.find(name), std::string::npos) << video.error().message;
  }
  auto missing = ImportVideo(dir / "missing.mp4", ImportParams{});
  ASSERT_FALSE(missing);
  EXPECT_EQ(missing.error().code, ErrorCode::kNotFound);
}

}  // namespace
}  // namespace swan::video
