#include "core/model/mask_sequence.h"

#include <gtest/gtest.h>

#include <opencv2/core.hpp>
#include <opencv2/imgcodecs.hpp>

#include "tests/core/model/model_test_util.h"
#include "tests/support/temp_dir.h"

namespace swan {
namespace {

namespace fs = std::filesystem;

constexpr int kWidth = 64;
constexpr int kHeight = 48;
constexpr int kFrames = 5;

// A filled disc whose radius grows with the frame index; anti-aliased edges add grey values.
cv::Mat DiscMask(int index, int width = kWidth, int height = kHeight) {
  cv::Mat mask(height, width, CV_8UC1, cv::Scalar(0));
  for (int y = 0; y < height; ++y) {
    for (int x = 0; x < width; ++x) {
      const int dx = x - width / 2;
      const int dy = y - height / 2;
      const int r = 5 + 3 * index;
      const int d2 = dx * dx + dy * dy;
      mask.at<std::uint8_t>(y, x) = d2 < r * r ? 255 : (d2 < (r + 1) * (r + 1) ? 100 : 0);
    }
  }
  return mask;
}

MaskSequence DiscMasks() {
  MaskSequence masks(kWidth, kHeight);
  masks.Reserve(kFrames);
  for (int i = 0; i < kFrames; ++i) EXPECT_TRUE(masks.AppendMask(DiscMask(i)));
  return masks;
}

TEST(MaskSequence, BinarisesAppendedMasksAndCountsTheirArea) {
  const MaskSequence masks = DiscMasks();
  for (int i = 0; i < kFrames; ++i) {
    const cv::Mat expected = DiscMask(i) > 127;
    EXPECT_EQ(cv::norm(masks.Frame(i), expected, cv::NORM_INF), 0.0);
    EXPECT_EQ(masks.Area(i), cv::countNonZero(expected));
  }
  EXPECT_LT(masks.Area(0), masks.Area(kFrames - 1));
  EXPECT_EQ(masks.Frame(1).data, masks.Frame(1).data);
}

TEST(MaskSequence, RejectsMasksOfTheWrongSizeOrType) {
  MaskSequence masks(kWidth, kHeight);
  EXPECT_FALSE(masks.AppendMask(DiscMask(0, kWidth, kHeight + 2)));
  EXPECT_FALSE(masks.AppendMask(cv::Mat(kHeight, kWidth, CV_8UC3, cv::Scalar(0))));
  EXPECT_EQ(masks.FrameCount(), 0);
}

TEST(MaskSequence, RoundTripsThroughItsArtifactDirectory) {
  testing::TempDir dir;
  const MaskSequence masks = DiscMasks();
  ASSERT_TRUE(SaveMaskSequence(masks, dir.Path()));
  EXPECT_TRUE(fs::exists(dir / "masks.json"));
  auto loaded = LoadMaskSequence(dir.Path());
  ASSERT_TRUE(loaded) << loaded.error().message;
  EXPECT_EQ(loaded->Width(), kWidth);
  EXPECT_EQ(loaded->Height(), kHeight);
  ASSERT_EQ(loaded->FrameCount(), kFrames);
  for (int i = 0; i < kFrames; ++i) {
    EXPECT_EQ(cv::norm(loaded->Frame(i), masks.Frame(i), cv::NORM_INF), 0.0) << "mask " << i;
  }
}

TEST(MaskSequence, ThresholdsGreyMasksEditedByHand) {
  testing::TempDir dir;
  ASSERT_TRUE(SaveMaskSequence(DiscMasks(), dir.Path()));
  ASSERT_TRUE(cv::imwrite((dir / "masks/000000.png").string(), DiscMask(0)));
  auto loaded = LoadMaskSequence(dir.Path());
  ASSERT_TRUE(loaded) << loaded.error().message;
  EXPECT_EQ(cv::norm(loaded->Frame(0), DiscMask(0) > 127, cv::NORM_INF), 0.0);
}

TEST(MaskSequence, RejectsATruncatedOrWrongSizeMaskNamingIt) {
  testing::TempDir dir;
  ASSERT_TRUE(SaveMaskSequence(DiscMasks(), dir.Path()));
  testing::TruncateFile(dir / "masks/000002.png", 0.5);
  EXPECT_TRUE(testing::IsCorruptNaming(LoadMaskSequence(dir.Path()), "000002.png"));

  ASSERT_TRUE(cv::imwrite((dir / "masks/000002.png").string(), DiscMask(2, kWidth, kHeight / 2)));
  EXPECT_TRUE(testing::IsCorruptNaming(LoadMaskSequence(dir.Path()), "000002.png"));
}

TEST(MaskSequence, RejectsCorruptMetadataNamingTheFile) {
  testing::TempDir dir;
  ASSERT_TRUE(SaveMaskSequence(DiscMasks(), dir.Path()));
  testing::TruncateFile(dir / "masks.json", 0.7);
  EXPECT_TRUE(testing::IsCorruptNaming(LoadMaskSequence(dir.Path()), "masks.json"));
  EXPECT_TRUE(testing::FailsWith(LoadMaskSequence(dir / "absent"), ErrorCode::kNotFound, "absent"));
}

}  // namespace
}  // namespace swan
