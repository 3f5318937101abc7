#include "render/show/show_renderer.h"

#include <gtest/gtest.h>
#include <tbb/global_control.h>

#include <opencv2/core.hpp>
#include <opencv2/imgproc.hpp>

#include "render/gl/framebuffer.h"
#include "tests/data/synthetic_show.h"
#include "tests/render/gl/gl_test_env.h"

namespace swan::render {
namespace {

constexpr int kWidth = 160;
constexpr int kHeight = 120;
// A drone's centre is where ProjectToPixel puts it, up to float matrices and the brightness
// centroid's quantisation.
constexpr double kCentroidTolerancePx = 0.35;
// The night sky is darker than this in every channel; a lit drone or a dark body is brighter.
constexpr int kSkyMaxLevel = 40;

DroneTrack StillDrone(const Eigen::Vector3d& position, std::vector<LedKeyframe> leds,
                      std::vector<PhaseSpan> phases = {}) {
  DroneTrack track;
  track.path = PiecewisePolynomial::Constant(position, 0.0, 10.0, 3);
  track.pad_m = Eigen::Vector3d(position.x(), position.y(), 0.0);
  track.leds.keyframes = std::move(leds);
  track.phases = std::move(phases);
  return track;
}

Show ShowOf(std::vector<DroneTrack> drones) {
  Show show;
  show.duration_s = 10.0;
  show.vehicle_preset = "test";
  show.drones = std::move(drones);
  return show;
}

// Only the drones: no ground, pads or box to confuse pixel measurements.
ShowRenderOptions DronesOnly() {
  ShowRenderOptions options;
  options.show_ground = false;
  options.show_pads = false;
  options.show_volume = false;
  return options;
}

Camera LookingAtOrigin() {
  Camera camera;
  camera.eye = Eigen::Vector3d(3.0, -20.0, 6.0);
  camera.target = Eigen::Vector3d(0.0, 0.0, 5.0);
  return camera;
}

class ShowRendererTest : public ::testing::Test {
 protected:
  void SetUp() override {
    ASSERT_TRUE(testing::TestGlContext().MakeCurrent());
    auto created = ShowRenderer::Create(testing::TestGlContext());
    ASSERT_TRUE(created) << created.error().message;
    renderer_ = std::move(*created);
  }

  cv::Mat Render(const Show& show, double t, const Camera& camera, const ShowRenderOptions& options,
                 int width = kWidth, int height = kHeight) {
    renderer_->SetShow(show);
    auto image = renderer_->Render(t, camera, width, height, options);
    EXPECT_TRUE(image) << image.error().message;
    return image ? *image : cv::Mat();
  }

  std::unique_ptr<ShowRenderer> renderer_;
};

// The brightness-weighted centre (pixel coordinates, top-left origin) of pixels brighter than
// the sky in a window around `around`.
Eigen::Vector2d BrightCentroid(const cv::Mat& image, const Eigen::Vector2d& around, int radius) {
  cv::Mat grey;
  cv::cvtColor(image, grey, cv::COLOR_BGR2GRAY);
  double sum = 0.0;
  Eigen::Vector2d weighted = Eigen::Vector2d::Zero();
  for (int y = static_cast<int>(around.y()) - radius; y <= around.y() + radius; ++y) {
    for (int x = static_cast<int>(around.x()) - radius; x <= around.x() + radius; ++x) {
      if (x < 0 || y < 0 || x >= image.cols || y >= image.rows) continue;
      const double w = std::max(0, grey.at<std::uint8_t>(y, x) - kSkyMaxLevel);
      sum += w;
      weighted += w * Eigen::Vector2d(x + 0.5, y + 0.5);
    }
  }
  return sum > 0.0 ? Eigen::Vector2d(weighted / sum) : Eigen::Vector2d(-1.0, -1.0);
}

int MaxLevelNear(const cv::Mat& image, const Eigen::Vector2d& pixel, int radius) {
  const cv::Rect window(static_cast<int>(pixel.x()) - radius, static_cast<int>(pixel.y()) - radius,
                        2 * radius + 1, 2 * radius + 1);
  double max_value = 0.0;
  cv::minMaxLoc(image(window & cv::Rect(0, 0, image.cols, image.rows)).reshape(1), nullptr,
                &max_value);
  return static_cast<int>(max_value);
}

TEST_F(ShowRendererTest, ADroneLandsOnThePixelProjectToPixelPredicts) {
  const Camera camera = LookingAtOrigin();
  for (const Eigen::Vector3d& position :
       {Eigen::Vector3d(0.0, 0.0, 5.0), Eigen::Vector3d(-4.2, 3.0, 7.3),
        Eigen::Vector3d(5.1, -2.0, 2.2), Eigen::Vector3d(1.37, 8.0, 9.9)}) {
    SCOPED_TRACE(position.transpose());
    const Show show = ShowOf({StillDrone(position, {{0.0, {255, 255, 255}}})});
    const cv::Mat image = Render(show, 5.0, camera, DronesOnly());
    const auto expected = ProjectToPixel(camera, position, kWidth, kHeight);
    ASSERT_TRUE(expected);
    const Eigen::Vector2d centroid = BrightCentroid(image, *expected, 12);
    EXPECT_NEAR(centroid.x(), expected->x(), kCentroidTolerancePx);
    EXPECT_NEAR(centroid.y(), expected->y(), kCentroidTolerancePx);
  }
}

TEST_F(ShowRendererTest, DronesGlowInTheirLedColourOverADarkSky) {
  const Camera camera = LookingAtOrigin();
  const Eigen::Vector3d position(0.0, 0.0, 5.0);
  const Show show = ShowOf({StillDrone(position, {{0.0, {255, 40, 0}}})});
  const cv::Mat image = Render(show, 5.0, camera, DronesOnly());
  const Eigen::Vector2d p = *ProjectToPixel(camera, position, kWidth, kHeight);
  const cv::Vec3b& centre = image.at<cv::Vec3b>(static_cast<int>(p.y()), static_cast<int>(p.x()));
  EXPECT_GT(centre[2], 200);  // red
  EXPECT_GT(centre[2], centre[0] + 60);
  // The halo, a few pixels out, is still red-tinted but dimmer than the body.
  const cv::Vec3b& halo = image.at<cv::Vec3b>(static_cast<int>(p.y()), static_cast<int>(p.x()) + 3);
  EXPECT_GT(halo[2], kSkyMaxLevel);
  EXPECT_LT(halo[2], centre[2]);
  EXPECT_GT(halo[2], halo[0]);
  // Far from the drone: night sky.
  EXPECT_LT(image.at<cv::Vec3b>(5, 5)[2], kSkyMaxLevel);
  EXPECT_LT(image.at<cv::Vec3b>(5, 5)[0], kSkyMaxLevel);
}

TEST_F(ShowRendererTest, DronesWithLedsOffAreHiddenWhenLitAndDarkBodiesInLitAndDark) {
  const Camera camera = LookingAtOrigin();
  const Eigen::Vector3d lit_position(-3.0, 0.0, 5.0);
  const Eigen::Vector3d dark_position(3.0, 0.0, 5.0);
  const Show show =
      ShowOf({StillDrone(lit_position, {{0.0, {0, 255, 0}}}), StillDrone(dark_position, {})});
  const Eigen::Vector2d lit_px = *ProjectToPixel(camera, lit_position, kWidth, kHeight);
  const Eigen::Vector2d dark_px = *ProjectToPixel(camera, dark_position, kWidth, kHeight);

  ShowRenderOptions options = DronesOnly();
  options.drone_style = DroneStyle::kLit;
  const cv::Mat lit_only = Render(show, 5.0, camera, options);
  EXPECT_GT(MaxLevelNear(lit_only, lit_px, 2), 200);
  EXPECT_LT(MaxLevelNear(lit_only, dark_px, 4), kSkyMaxLevel);

  options.drone_style = DroneStyle::kLitAndDark;
  const cv::Mat with_dark = Render(show, 5.0, camera, options);
  const int dark_level = MaxLevelNear(with_dark, dark_px, 2);
  EXPECT_GT(dark_level, kSkyMaxLevel);
  EXPECT_LT(dark_level, 100) << "a dark body, not a light";
}

TEST_F(ShowRendererTest, AllocationStyleShowsIdleDronesAndTintsNewlyAllocatedOnesGreen) {
  const Camera camera = LookingAtOrigin();
  const Eigen::Vector3d idle_position(-3.0, 0.0, 5.0);
  const Eigen::Vector3d rising_position(3.0, 0.0, 5.0);
  const Show show = ShowOf({StillDrone(idle_position, {}),
                            StillDrone(rising_position, {}, {{4.0, 6.0, FlightPhase::kTakeoff}})});
  const Eigen::Vector2d idle_px = *ProjectToPixel(camera, idle_position, kWidth, kHeight);
  const Eigen::Vector2d rising_px = *ProjectToPixel(camera, rising_position, kWidth, kHeight);

  ShowRenderOptions options = DronesOnly();
  const cv::Mat lit_only = Render(show, 5.0, camera, options);
  EXPECT_LT(MaxLevelNear(lit_only, idle_px, 4), kSkyMaxLevel);
  EXPECT_LT(MaxLevelNear(lit_only, rising_px, 4), kSkyMaxLevel);

  options.drone_style = DroneStyle::kAllocation;
  const cv::Mat all = Render(show, 5.0, camera, options);
  const cv::Vec3b& idle =
      all.at<cv::Vec3b>(static_cast<int>(idle_px.y()), static_cast<int>(idle_px.x()));
  const cv::Vec3b& rising =
      all.at<cv::Vec3b>(static_cast<int>(rising_px.y()), static_cast<int>(rising_px.x()));
  EXPECT_GT(idle[0], kSkyMaxLevel);  // grey: all channels alike
  EXPECT_NEAR(idle[1], idle[2], 20);
  EXPECT_GT(rising[1], 200);  // green
  EXPECT_GT(rising[1], rising[2] + 40);
}

TEST_F(ShowRendererTest, TheTopViewPutsPlusXRightAndPlusYUp) {
  const Show show = ShowOf({StillDrone({5.0, 0.0, 10.0}, {{0.0, {255, 0, 0}}}),
                            StillDrone({-5.0, 0.0, 10.0}, {{0.0, {0, 0, 255}}}),
                            StillDrone({0.0, 5.0, 10.0}, {{0.0, {0, 255, 0}}})});
  renderer_->SetShow(show);
  const Camera camera =
      PresetCamera(CameraPreset::kTop, renderer_->ShowBox(), static_cast<double>(kWidth) / kHeight);
  const cv::Mat image = Render(show, 5.0, camera, DronesOnly());
  cv::Mat channels[3];
  cv::split(image, channels);
  // Where one channel outshines another: the centroid of the difference image, ignoring the
  // sky's faint blue tint.
  const auto centroid = [](cv::Mat difference) {
    difference.setTo(0, difference < kSkyMaxLevel);
    const cv::Moments m = cv::moments(difference);
    return cv::Point2d(m.m10 / m.m00 + 0.5, m.m01 / m.m00 + 0.5);
  };
  const cv::Point2d red_at = centroid(channels[2] - channels[0]);
  const cv::Point2d blue_at = centroid(channels[0] - channels[2]);
  const cv::Point2d green_at = centroid(channels[1] - channels[2]);
  EXPECT_GT(red_at.x, kWidth / 2 + 10) << "+x is on the right";
  EXPECT_LT(blue_at.x, kWidth / 2 - 10);
  EXPECT_LT(green_at.y, kHeight / 2 - 10) << "+y is up";
  const Eigen::Vector2d red_px = *ProjectToPixel(camera, {5.0, 0.0, 10.0}, kWidth, kHeight);
  EXPECT_NEAR(red_at.x, red_px.x(), kCentroidTolerancePx);
  EXPECT_NEAR(red_at.y, red_px.y(), kCentroidTolerancePx);
}

TEST_F(ShowRendererTest, TheGroundPadsAndVolumeAppearBelowTheSkyInTheAudienceView) {
  const Show show = testing::SyntheticShowPlan().show;
  renderer_->SetShow(show);
  const Camera camera = PresetCamera(CameraPreset::kAudience, renderer_->ShowBox(),
                                     static_cast<double>(kWidth) / kHeight);
  ShowRenderOptions options;
  options.show_volume = false;
  const cv::Mat image = Render(show, 0.0, camera, options);  // every drone on its pad, LEDs off
  // Zenith darker than the horizon glow; the ground in the lower part of the image.
  const auto mean_row = [&](int y) { return cv::mean(image.row(y))[0]; };
  EXPECT_LT(mean_row(0), mean_row(kHeight / 2 - 8));
  const auto pad_px = ProjectToPixel(camera, show.drones[0].pad_m, kWidth, kHeight);
  ASSERT_TRUE(pad_px);
  EXPECT_GT(pad_px->y(), kHeight / 2.0);
  options.show_volume = true;
  const cv::Mat boxed = Render(show, 0.0, camera, options);
  EXPECT_GT(cv::norm(boxed, image, cv::NORM_L1), 0.0) << "the volume box adds lines";
}

TEST_F(ShowRendererTest, TrailsAddLightAlongThePastPath) {
  DroneTrack moving;
  // Along +x at 1 m/s at 5 m height: p(t) = (t - 5, 0, 5).
  moving.path = PiecewisePolynomial(1, {0.0, 10.0}, {-5.0, 1.0, 0.0, 0.0, 5.0, 0.0});
  moving.leds.keyframes = {{0.0, {255, 255, 0}}};
  const Show show = ShowOf({moving});
  const Camera camera = LookingAtOrigin();
  ShowRenderOptions options = DronesOnly();
  const cv::Mat plain = Render(show, 6.0, camera, options);
  options.trail_s = 3.0;
  const cv::Mat trailed = Render(show, 6.0, camera, options);
  const Eigen::Vector2d behind = *ProjectToPixel(camera, {-0.5, 0.0, 5.0}, kWidth, kHeight);
  const int x = static_cast<int>(behind.x());
  const int y = static_cast<int>(behind.y());
  EXPECT_LT(MaxLevelNear(plain, behind, 0), kSkyMaxLevel);
  EXPECT_GT(trailed.at<cv::Vec3b>(y, x)[2], plain.at<cv::Vec3b>(y, x)[2] + 20);
}

TEST_F(ShowRendererTest, RenderingIsDeterministicForAnyThreadCount) {
  const Show show = testing::SyntheticShowPlan().show;
  renderer_->SetShow(show);
  const Camera camera = PresetCamera(CameraPreset::kOrbit, renderer_->ShowBox(),
                                     static_cast<double>(kWidth) / kHeight, 0.7);
  ShowRenderOptions options;
  options.trail_s = 1.0;
  const cv::Mat a = Render(show, 12.0, camera, options);
  cv::Mat b;
  {
    tbb::global_control one(tbb::global_control::max_allowed_parallelism, 1);
    b = Render(show, 12.0, camera, options);
  }
  EXPECT_EQ(cv::norm(a, b, cv::NORM_INF), 0.0);
}

TEST_F(ShowRendererTest, ZeroSizesAndInvalidOptionsAreRejected) {
  const Show show = ShowOf({StillDrone({0, 0, 5}, {{0.0, {255, 255, 255}}})});
  renderer_->SetShow(show);
  auto zero = renderer_->Render(1.0, LookingAtOrigin(), 0, 10, {});
  ASSERT_FALSE(zero);
  EXPECT_EQ(zero.error().code, ErrorCode::kInvalidArgument);
  EXPECT_NE(zero.error().message.find("0x10"), std::string::npos);
  ShowRenderOptions bad;
  bad.glow_strength = -1.0;
  auto invalid = renderer_->Render(1.0, LookingAtOrigin(), 10, 10, bad);
  ASSERT_FALSE(invalid);
  EXPECT_EQ(invalid.error().code, ErrorCode::kInvalidParams);
}

TEST_F(ShowRendererTest, DrawRendersIntoTheCallersFramebuffer) {
  const Show show = ShowOf({StillDrone({0, 0, 5}, {{0.0, {255, 255, 255}}})});
  renderer_->SetShow(show);
  auto target = Framebuffer::Create(testing::TestGlContext(), kWidth, kHeight);
  ASSERT_TRUE(target);
  target->Bind();
  ASSERT_TRUE(renderer_->Draw(1.0, LookingAtOrigin(), kWidth, kHeight, DronesOnly()));
  auto drawn = target->ReadColour();
  ASSERT_TRUE(drawn);
  const cv::Mat rendered = Render(show, 1.0, LookingAtOrigin(), DronesOnly());
  EXPECT_EQ(cv::norm(*drawn, rendered, cv::NORM_INF), 0.0);
}

}  // namespace
}  // namespace swan::render
