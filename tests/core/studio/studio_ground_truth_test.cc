#include "core/studio/studio_ground_truth.h"

#include <gtest/gtest.h>

#include <filesystem>
#include <opencv2/core.hpp>
#include <opencv2/imgcodecs.hpp>

#include "tests/support/temp_dir.h"

namespace swan::studio {
namespace {

// One quantisation step of the surface coordinates.
constexpr float kCoordinateStep = 1.0F / kSurfaceCoordinateScale;

StudioGroundTruth SyntheticTruth(int frames) {
  StudioGroundTruth truth;
  truth.width = 8;
  truth.height = 6;
  truth.fps = 16.0;
  truth.masks = MaskSequence(truth.width, truth.height);
  truth.parts = {{1, "torso"}, {2, "head"}};
  for (int i = 0; i < frames; ++i) {
    cv::Mat surface(truth.height, truth.width, CV_16UC3, cv::Scalar(0, 0, 0));
    cv::Mat mask(truth.height, truth.width, CV_8UC1, cv::Scalar(0));
    for (int x = 2; x < 5 + i; ++x) {
      surface.at<cv::Vec3w>(3, x) =
          EncodeSurfacePixel({1 + x % 2, 0.1F * static_cast<float>(x), 0.25F});
      mask.at<unsigned char>(3, x) = 255;
    }
    EXPECT_TRUE(truth.masks.AppendMask(mask));
    truth.surface.push_back(surface);
    StudioCamera camera;
    camera.eye.x() = i;
    truth.cameras.push_back(camera);
  }
  return truth;
}

TEST(StudioGroundTruth, EncodesAndDecodesSurfacePixels) {
  const SurfaceSample sample = DecodeSurfacePixel(EncodeSurfacePixel({7, 0.25F, 1.0F}));
  EXPECT_EQ(sample.part, 7);
  EXPECT_NEAR(sample.u, 0.25F, kCoordinateStep);
  EXPECT_NEAR(sample.v, 1.0F, kCoordinateStep);
  EXPECT_EQ(EncodeSurfacePixel({0, 0.5F, 0.5F}), cv::Vec3w(0, 0, 0));
}

TEST(StudioGroundTruth, RoundTripsThroughItsDirectory) {
  testing::TempDir dir;
  const StudioGroundTruth truth = SyntheticTruth(3);
  ASSERT_TRUE(SaveStudioGroundTruth(truth, dir / "gt"));
  auto loaded = LoadStudioGroundTruth(dir / "gt");
  ASSERT_TRUE(loaded) << loaded.error().message;
  ASSERT_EQ(loaded->FrameCount(), 3);
  ASSERT_EQ(loaded->surface.size(), 3U);
  for (int i = 0; i < 3; ++i) {
    EXPECT_EQ(cv::norm(loaded->surface[static_cast<std::size_t>(i)],
                       truth.surface[static_cast<std::size_t>(i)], cv::NORM_INF),
              0.0);
    EXPECT_EQ(cv::norm(loaded->masks.Frame(i), truth.masks.Frame(i), cv::NORM_INF), 0.0);
    EXPECT_DOUBLE_EQ(loaded->cameras[static_cast<std::size_t>(i)].eye.x(), i);
  }
  EXPECT_EQ(loaded->parts.size(), 2U);
  EXPECT_EQ(loaded->parts[1].name, "head");
  // RGB readers see the part id in the red channel: OpenCV's BGR order puts it last.
  const cv::Mat file =
      cv::imread((dir / "gt" / "surface" / "000000.png").string(), cv::IMREAD_UNCHANGED);
  ASSERT_EQ(file.type(), CV_16UC3);
  EXPECT_EQ(file.at<cv::Vec3w>(3, 2)[2], 1);
}

TEST(StudioGroundTruth, AMissingOrMisshapenSurfaceMapIsReported) {
  testing::TempDir dir;
  ASSERT_TRUE(SaveStudioGroundTruth(SyntheticTruth(2), dir / "gt"));
  std::filesystem::remove(dir / "gt" / "surface" / "000001.png");
  auto missing = LoadStudioGroundTruth(dir / "gt");
  ASSERT_FALSE(missing);
  EXPECT_EQ(missing.error().code, ErrorCode::kNotFound);
  EXPECT_NE(missing.error().message.find("000001.png"), std::string::npos);
  cv::imwrite((dir / "gt" / "surface" / "000001.png").string(),
              cv::Mat(6, 8, CV_8UC3, cv::Scalar(1, 2, 3)));
  auto wrong = LoadStudioGroundTruth(dir / "gt");
  ASSERT_FALSE(wrong);
  EXPECT_EQ(wrong.error().code, ErrorCode::kCorruptData);
  EXPECT_FALSE(LoadStudioGroundTruth(dir / "nothing"));
}

}  // namespace
}  // namespace swan::studio
