#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <opencv2/core.hpp>
#include <string>

#include "core/media/video_reader.h"
#include "core/media/video_writer.h"
#include "tests/core/model/model_test_util.h"
#include "tests/support/temp_dir.h"

namespace swan::media {
namespace {

namespace fs = std::filesystem;
using testing::FailsWith;

constexpr int kWidth = 64;
constexpr int kHeight = 48;
constexpr double kFps = 16.0;
constexpr int kFrames = 24;
// Lossy H.264 at CRF 18 and BT.601 limited-range YUV round trips flat colours within a few
// levels; chroma subsampling around the sharp square moves a frame's mean by up to ~4.
constexpr double kMeanColourTolerance = 6.0;

// Frame i: a flat colour that changes with i, plus a moving bright square (so the encoder sees
// motion and the decoder has to get frame order right).
cv::Mat TestFrame(int i, int width = kWidth, int height = kHeight) {
  cv::Mat frame(height, width, CV_8UC3,
                cv::Scalar(10 * (i % 20), 200 - 5 * (i % 30), 40 + 3 * (i % 50)));
  const int x = (i * 3) % (width - 8);
  frame(cv::Rect(x, height / 4, 8, 8)).setTo(cv::Scalar(255, 255, 255));
  return frame;
}

void WriteTestVideo(const fs::path& path, int frames, int width = kWidth, int height = kHeight) {
  VideoWriter writer;
  ASSERT_TRUE(writer.Open(path, width, height, kFps));
  for (int i = 0; i < frames; ++i) ASSERT_TRUE(writer.Write(TestFrame(i, width, height)));
  ASSERT_TRUE(writer.Close());
}

bool HasTemporaryFiles(const fs::path& dir) {
  for (const auto& entry : fs::directory_iterator(dir)) {
    if (entry.path().filename().string().find(".tmp-") != std::string::npos) return true;
  }
  return false;
}

TEST(VideoFile, AWrittenVideoReadsBackWithItsFrameCountSizeRateAndColours) {
  swan::testing::TempDir dir;
  const fs::path file = dir / "clip.mp4";
  VideoWriter writer;
  ASSERT_TRUE(writer.Open(file, kWidth, kHeight, kFps));
  EXPECT_TRUE(writer.EncoderName() == "libx264" || !writer.Note().empty()) << writer.EncoderName();
  for (int i = 0; i < kFrames; ++i) ASSERT_TRUE(writer.Write(TestFrame(i)));
  EXPECT_EQ(writer.FramesWritten(), kFrames);
  EXPECT_FALSE(fs::exists(file)) << "the destination appears only on Close";
  ASSERT_TRUE(writer.Close());
  EXPECT_FALSE(writer.IsOpen());
  ASSERT_TRUE(fs::exists(file));
  EXPECT_FALSE(HasTemporaryFiles(dir.Path()));

  auto video = ReadVideoFile(file);
  ASSERT_TRUE(video) << video.error().message;
  EXPECT_EQ(video->FrameCount(), kFrames);
  EXPECT_EQ(video->Width(), kWidth);
  EXPECT_EQ(video->Height(), kHeight);
  EXPECT_NEAR(video->Fps(), kFps, 1e-6);
  for (int i = 0; i < kFrames; ++i) {
    const cv::Scalar expected = cv::mean(TestFrame(i));
    const cv::Scalar actual = cv::mean(video->Frame(i));
    for (int c = 0; c < 3; ++c) {
      EXPECT_NEAR(actual[c], expected[c], kMeanColourTolerance)
          << "frame " << i << " channel " << c;
    }
  }
}

TEST(VideoFile, MaxFramesReadsOnlyTheStartOfAClip) {
  swan::testing::TempDir dir;
  WriteTestVideo(dir / "clip.mp4", kFrames);
  VideoReadLimits limits;
  limits.max_frames = 5;
  auto video = ReadVideoFile(dir / "clip.mp4", limits);
  ASSERT_TRUE(video) << video.error().message;
  EXPECT_EQ(video->FrameCount(), 5);
}

TEST(VideoFile, AMemoryLimitBelowTheClipIsAnInvalidArgument) {
  swan::testing::TempDir dir;
  WriteTestVideo(dir / "clip.mp4", kFrames);
  VideoReadLimits limits;
  limits.max_bytes = std::size_t{kWidth} * kHeight * 3 * 4;
  EXPECT_TRUE(
      FailsWith(ReadVideoFile(dir / "clip.mp4", limits), ErrorCode::kInvalidArgument, "clip.mp4"));
}

TEST(VideoFile, OddSizesArePaddedToEvenOnes) {
  swan::testing::TempDir dir;
  WriteTestVideo(dir / "odd.mp4", 4, 33, 17);
  auto video = ReadVideoFile(dir / "odd.mp4");
  ASSERT_TRUE(video) << video.error().message;
  EXPECT_EQ(video->Width(), 34);
  EXPECT_EQ(video->Height(), 18);
}

TEST(VideoFile, TruncatedFilesAreRejectedNamingTheFile) {
  swan::testing::TempDir dir;
  WriteTestVideo(dir / "clip.mp4", kFrames);
  for (double keep : {0.6, 0.1, 0.001}) {
    SCOPED_TRACE(keep);
    const fs::path cut = dir / "cut.mp4";
    fs::copy_file(dir / "clip.mp4", cut, fs::copy_options::overwrite_existing);
    testing::TruncateFile(cut, keep);
    EXPECT_TRUE(FailsWith(ReadVideoFile(cut), ErrorCode::kCorruptData, "cut.mp4"));
  }
}

TEST(VideoFile, ANonVideoFileIsCorruptAndAMissingOneIsNotFound) {
  swan::testing::TempDir dir;
  std::ofstream(dir / "notes.mp4") << "these are not the frames you are looking for\n";
  EXPECT_TRUE(FailsWith(ReadVideoFile(dir / "notes.mp4"), ErrorCode::kCorruptData, "notes.mp4"));
  EXPECT_TRUE(FailsWith(ReadVideoFile(dir / "absent.mp4"), ErrorCode::kNotFound, "absent.mp4"));
}

TEST(VideoWriter, AnAbandonedWriterLeavesNeitherTheDestinationNorATemporaryFile) {
  swan::testing::TempDir dir;
  {
    VideoWriter writer;
    ASSERT_TRUE(writer.Open(dir / "gone.mp4", kWidth, kHeight, kFps));
    ASSERT_TRUE(writer.Write(TestFrame(0)));
    EXPECT_TRUE(HasTemporaryFiles(dir.Path()));
  }
  EXPECT_FALSE(fs::exists(dir / "gone.mp4"));
  EXPECT_FALSE(HasTemporaryFiles(dir.Path()));
}

TEST(VideoWriter, ClosingWithoutFramesFailsAndWritesNothing) {
  swan::testing::TempDir dir;
  VideoWriter writer;
  ASSERT_TRUE(writer.Open(dir / "empty.mp4", kWidth, kHeight, kFps));
  EXPECT_TRUE(FailsWith(writer.Close(), ErrorCode::kInvalidArgument, "empty.mp4"));
  EXPECT_FALSE(fs::exists(dir / "empty.mp4"));
  EXPECT_FALSE(HasTemporaryFiles(dir.Path()));
}

TEST(VideoWriter, BadArgumentsAreRejectedBeforeAnythingIsWritten) {
  swan::testing::TempDir dir;
  VideoWriter writer;
  EXPECT_TRUE(
      FailsWith(writer.Open(dir / "a.mp4", 0, 10, kFps), ErrorCode::kInvalidArgument, "0x10"));
  EXPECT_TRUE(
      FailsWith(writer.Open(dir / "a.mp4", 10, 10, 0.0), ErrorCode::kInvalidArgument, "a.mp4"));
  EXPECT_TRUE(FailsWith(writer.Open(dir / "a.unknownext", 10, 10, kFps),
                        ErrorCode::kInvalidArgument, "a.unknownext"));
  VideoWriterOptions options;
  options.preset = "ludicrous";
  EXPECT_TRUE(FailsWith(writer.Open(dir / "a.mp4", 10, 10, kFps, options),
                        ErrorCode::kInvalidParams, "ludicrous"));
  EXPECT_TRUE(fs::is_empty(dir.Path()));

  ASSERT_TRUE(writer.Open(dir / "a.mp4", kWidth, kHeight, kFps));
  EXPECT_TRUE(FailsWith(writer.Write(TestFrame(0, kWidth + 2, kHeight)),
                        ErrorCode::kInvalidArgument, "64x48"));
  cv::Mat grey(kHeight, kWidth, CV_8UC1, cv::Scalar(3));
  EXPECT_TRUE(FailsWith(writer.Write(grey), ErrorCode::kInvalidArgument, "BGR"));
  EXPECT_TRUE(writer.Write(TestFrame(0)));
  EXPECT_TRUE(writer.Close());
  EXPECT_TRUE(FailsWith(writer.Write(TestFrame(0)), ErrorCode::kInvalidArgument, "not open"));
}

}  // namespace
}  // namespace swan::media
