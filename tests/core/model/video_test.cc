#include "core/model/video.h"

#include <gtest/gtest.h>

#include <atomic>
#include <opencv2/core.hpp>

#include "core/common/atomic_file.h"
#include "tests/core/model/model_test_util.h"
#include "tests/support/temp_dir.h"

namespace swan {
namespace {

namespace fs = std::filesystem;

constexpr int kWidth = 64;
constexpr int kHeight = 48;
constexpr int kFrames = 5;
constexpr double kFps = 24.0;
// cv::Mat's header plus vector slack: what a frame may cost beyond its pixels.
constexpr std::size_t kBookkeepingBytesPerFrame = 256;

cv::Mat PatternFrame(int index, int width = kWidth, int height = kHeight) {
  cv::Mat frame(height, width, CV_8UC3);
  for (int y = 0; y < height; ++y) {
    for (int x = 0; x < width; ++x) {
      for (int c = 0; c < 3; ++c) {
        frame.at<cv::Vec3b>(y, x)[c] =
            static_cast<std::uint8_t>((x * 7 + y * 13 + c * 50 + index * 31) % 256);
      }
    }
  }
  return frame;
}

Video PatternVideo() {
  Video video(kWidth, kHeight, kFps);
  video.Reserve(kFrames);
  for (int i = 0; i < kFrames; ++i) EXPECT_TRUE(video.AppendFrame(PatternFrame(i)));
  return video;
}

bool SamePixels(const cv::Mat& a, const cv::Mat& b) {
  return a.size() == b.size() && a.type() == b.type() && cv::norm(a, b, cv::NORM_INF) == 0.0;
}

TEST(Video, ReportsItsSizeRateAndDuration) {
  const Video video = PatternVideo();
  EXPECT_EQ(video.Width(), kWidth);
  EXPECT_EQ(video.Height(), kHeight);
  EXPECT_EQ(video.FrameCount(), kFrames);
  EXPECT_DOUBLE_EQ(video.Fps(), kFps);
  EXPECT_DOUBLE_EQ(video.DurationS(), kFrames / kFps);
  EXPECT_DOUBLE_EQ(Video().DurationS(), 0.0);
}

TEST(Video, HoldsOnlyThePixelsPlusASmallConstantPerFrame) {
  const Video video = PatternVideo();
  const std::size_t pixels = static_cast<std::size_t>(kFrames) * kWidth * kHeight * 3;
  EXPECT_GE(video.MemoryBytes(), pixels);
  EXPECT_LE(video.MemoryBytes(), pixels + kFrames * kBookkeepingBytesPerFrame);
}

TEST(Video, FrameIsAHeaderIntoTheStorageNotACopy) {
  Video video = PatternVideo();
  EXPECT_EQ(video.Frame(2).data, video.Frame(2).data);
  video.Frame(2).at<cv::Vec3b>(0, 0) = cv::Vec3b(1, 2, 3);
  EXPECT_EQ(video.Frame(2).at<cv::Vec3b>(0, 0), cv::Vec3b(1, 2, 3));
}

TEST(Video, EarlierFramesDoNotMoveWhenFramesAreAppended) {
  Video video(kWidth, kHeight, kFps);
  video.Reserve(kFrames);
  ASSERT_TRUE(video.AppendFrame(PatternFrame(0)));
  const std::uint8_t* first = video.Frame(0).data;
  for (int i = 1; i < 3 * kFrames; ++i) ASSERT_TRUE(video.AppendFrame(PatternFrame(i)));
  EXPECT_EQ(video.Frame(0).data, first);
  EXPECT_TRUE(SamePixels(video.Frame(0), PatternFrame(0)));
}

TEST(Video, TakesOverAMovedFrameWithoutCopying) {
  Video video(kWidth, kHeight, kFps);
  cv::Mat frame = PatternFrame(0);
  const std::uint8_t* pixels = frame.data;
  ASSERT_TRUE(video.AppendFrame(std::move(frame)));
  EXPECT_EQ(video.Frame(0).data, pixels);
}

TEST(Video, CopiesAFrameThatIsARegionOfALargerImage) {
  Video video(kWidth, kHeight, kFps);
  const cv::Mat big = PatternFrame(0, 2 * kWidth, kHeight);
  ASSERT_TRUE(video.AppendFrame(big(cv::Rect(0, 0, kWidth, kHeight))));
  EXPECT_TRUE(video.Frame(0).isContinuous());
  EXPECT_NE(video.Frame(0).data, big.data);
  EXPECT_TRUE(SamePixels(video.Frame(0), big(cv::Rect(0, 0, kWidth, kHeight))));
}

TEST(Video, RejectsFramesOfTheWrongSizeOrType) {
  Video video(kWidth, kHeight, kFps);
  auto wrong_size = video.AppendFrame(PatternFrame(0, kWidth + 1, kHeight));
  ASSERT_FALSE(wrong_size);
  EXPECT_EQ(wrong_size.error().code, ErrorCode::kInvalidArgument);
  auto wrong_type = video.AppendFrame(cv::Mat(kHeight, kWidth, CV_8UC1, cv::Scalar(0)));
  ASSERT_FALSE(wrong_type);
  EXPECT_EQ(wrong_type.error().code, ErrorCode::kInvalidArgument);
  EXPECT_EQ(video.FrameCount(), 0);
}

TEST(Video, RoundTripsThroughItsArtifactDirectory) {
  testing::TempDir dir;
  const Video video = PatternVideo();
  std::atomic<int> reports{0};
  std::atomic<bool> reached_end{false};
  const Progress progress(
      [&](double fraction, std::string_view) {
        ++reports;
        if (fraction == 1.0) reached_end = true;
      },
      CancelToken());
  ASSERT_TRUE(SaveVideo(video, dir.Path(), progress));
  EXPECT_TRUE(fs::exists(dir / "video.json"));
  EXPECT_TRUE(fs::exists(dir / "frames/000004.png"));
  EXPECT_TRUE(reached_end);

  auto loaded = LoadVideo(dir.Path(), progress);
  ASSERT_TRUE(loaded) << loaded.error().message;
  EXPECT_EQ(loaded->Width(), kWidth);
  EXPECT_EQ(loaded->Height(), kHeight);
  EXPECT_EQ(loaded->FrameCount(), kFrames);
  EXPECT_DOUBLE_EQ(loaded->Fps(), kFps);
  for (int i = 0; i < kFrames; ++i) {
    EXPECT_TRUE(loaded->Frame(i).isContinuous());
    EXPECT_TRUE(SamePixels(loaded->Frame(i), video.Frame(i))) << "frame " << i;
  }
  EXPECT_GT(reports, 2 * kFrames);
}

TEST(Video, RejectsATruncatedFrameNamingIt) {
  testing::TempDir dir;
  ASSERT_TRUE(SaveVideo(PatternVideo(), dir.Path()));
  testing::TruncateFile(dir / "frames/000003.png", 0.5);
  EXPECT_TRUE(testing::IsCorruptNaming(LoadVideo(dir.Path()), "000003.png"));
}

TEST(Video, RejectsAFrameOfTheWrongSizeNamingIt) {
  testing::TempDir dir;
  ASSERT_TRUE(SaveVideo(PatternVideo(), dir.Path()));
  Video small(kWidth / 2, kHeight, kFps);
  ASSERT_TRUE(small.AppendFrame(PatternFrame(0, kWidth / 2, kHeight)));
  testing::TempDir other;
  ASSERT_TRUE(SaveVideo(small, other.Path()));
  fs::copy_file(other / "frames/000000.png", dir / "frames/000001.png",
                fs::copy_options::overwrite_existing);
  EXPECT_TRUE(testing::IsCorruptNaming(LoadVideo(dir.Path()), "000001.png"));
}

TEST(Video, RejectsCorruptMetadataNamingTheFile) {
  testing::TempDir dir;
  ASSERT_TRUE(SaveVideo(PatternVideo(), dir.Path()));
  testing::TruncateFile(dir / "video.json", 0.5);
  EXPECT_TRUE(testing::IsCorruptNaming(LoadVideo(dir.Path()), "video.json"));

  ASSERT_TRUE(
      WriteFileAtomic(dir / "video.json", std::string_view(R"({"format": "swan-video", "version": 1,
                                 "width": 64, "height": 48, "fps": -5, "frame_count": 5})")));
  auto bad_fps = LoadVideo(dir.Path());
  EXPECT_TRUE(testing::IsCorruptNaming(bad_fps, "video.json"));
  EXPECT_TRUE(testing::IsCorruptNaming(bad_fps, "fps"));

  ASSERT_TRUE(WriteFileAtomic(dir / "video.json",
                              std::string_view(R"({"format": "swan-masks", "version": 1})")));
  EXPECT_TRUE(testing::IsCorruptNaming(LoadVideo(dir.Path()), "video.json"));
}

TEST(Video, ReportsMissingArtifactsAsNotFound) {
  testing::TempDir dir;
  EXPECT_TRUE(testing::FailsWith(LoadVideo(dir / "absent"), ErrorCode::kNotFound, "absent"));
  ASSERT_TRUE(SaveVideo(PatternVideo(), dir.Path()));
  fs::remove(dir / "frames/000002.png");
  EXPECT_TRUE(testing::FailsWith(LoadVideo(dir.Path()), ErrorCode::kNotFound, "000002.png"));
}

TEST(Video, HonoursCancellation) {
  testing::TempDir dir;
  const Video video = PatternVideo();
  ASSERT_TRUE(SaveVideo(video, dir.Path()));
  CancelToken token;
  token.Cancel();
  const Progress cancelled([](double, std::string_view) {}, token);
  testing::TempDir other;
  EXPECT_TRUE(
      testing::FailsWith(SaveVideo(video, other.Path(), cancelled), ErrorCode::kCancelled, ""));
  EXPECT_FALSE(fs::exists(other / "video.json"));
  EXPECT_TRUE(testing::FailsWith(LoadVideo(dir.Path(), cancelled), ErrorCode::kCancelled, ""));
}

}  // namespace
}  // namespace swan
