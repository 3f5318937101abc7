// The studio's model subject through the renderer: the generated skinned glTF worm of
// tests/core/studio/model_fixture.h (with its own UVs and with the procedural parameterisation),
// ground-truth consistency as for the built-in subjects, and a snapshot.
#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <opencv2/core.hpp>
#include <string>

#include "core/studio/studio_ground_truth.h"
#include "core/studio/studio_scene.h"
#include "render/gl/framebuffer.h"
#include "render/studio/studio_renderer.h"
#include "tests/core/studio/model_fixture.h"
#include "tests/render/gl/gl_test_env.h"
#include "tests/support/image_compare.h"
#include "tests/support/temp_dir.h"

namespace swan::render {
namespace {

namespace fs = std::filesystem;

// As in studio_renderer_test.cc: surface coordinates are quantised (u to 15 bits in the GL pass)
// and drawn in single precision.
constexpr double kReprojectionTolerancePx = 0.75;
constexpr double kTrackingToleranceFootprints = 1.5;
constexpr double kMinTrackedFraction = 0.9;

studio::StudioScene WormScene(const testing::TempDir& dir, bool uv, int width, int height,
                              int frames) {
  testing::WormOptions options;
  options.uv = uv;
  const fs::path file = dir / (uv ? "worm.gltf" : "worm_plain.gltf");
  EXPECT_TRUE(testing::WriteWormGltf(file, options));
  studio::StudioParams params;
  params.subject = studio::StudioSubject::kModel;
  params.model_file = file.string();
  params.width_px = width;
  params.height_px = height;
  params.frames = frames;
  auto scene = studio::BuildStudioScene(params);
  EXPECT_TRUE(scene) << (scene ? "" : scene.error().message);
  return *scene;
}

double PixelFootprintM(const studio::StudioCamera& camera, const Eigen::Vector3d& point,
                       int height) {
  const double depth = (point - camera.eye).dot((camera.target - camera.eye).normalized());
  return depth * 2.0 * std::tan(0.5 * camera.vertical_fov_deg * M_PI / 180.0) / height;
}

TEST(StudioModelRender, TheMaskIsExactlyTheSupportOfTheSurfaceMap) {
  testing::TempDir dir;
  for (const bool uv : {true, false}) {
    const auto scene = WormScene(dir, uv, 160, 90, 17);
    auto renderer = StudioRenderer::Create(testing::TestGlContext(), scene);
    ASSERT_TRUE(renderer) << renderer.error().message;
    for (const int frame : {0, 8, 16}) {
      auto images = (*renderer)->Render(scene.Frame(frame));
      ASSERT_TRUE(images) << images.error().message;
      int covered = 0;
      int parts_seen[3] = {0, 0, 0};
      for (int y = 0; y < 90; ++y) {
        for (int x = 0; x < 160; ++x) {
          const auto sample = studio::DecodeSurfacePixel(images->surface.at<cv::Vec3w>(y, x));
          const bool subject = images->mask.at<unsigned char>(y, x) == 255;
          ASSERT_EQ(subject, sample.part > 0) << "frame " << frame << " at " << x << "," << y;
          ASSERT_LE(sample.part, 2);
          ++parts_seen[sample.part];
          covered += subject ? 1 : 0;
        }
      }
      EXPECT_GT(covered, 400) << "uv " << uv << " frame " << frame;
      EXPECT_GT(parts_seen[1], 100) << "the root bone's part is in view";
      EXPECT_GT(parts_seen[2], 100) << "the tip bone's part is in view";
    }
  }
}

TEST(StudioModelRender, ASurfacePointsProjectionMovesWithTheRenderedPixel) {
  testing::TempDir dir;
  for (const bool uv : {true, false}) {
    constexpr int kWidth = 320;
    constexpr int kHeight = 180;
    const auto scene = WormScene(dir, uv, kWidth, kHeight, 12);
    auto renderer = StudioRenderer::Create(testing::TestGlContext(), scene);
    ASSERT_TRUE(renderer) << renderer.error().message;
    constexpr int kFrame = 10;
    const studio::PosedFrame posed_now = scene.Frame(kFrame);
    const studio::PosedFrame posed_next = scene.Frame(kFrame + 1);
    auto now = (*renderer)->Render(posed_now);
    auto next = (*renderer)->Render(posed_next);
    ASSERT_TRUE(now && next);
    const Camera camera_now = ToRenderCamera(scene.Camera(kFrame));
    const Camera camera_next = ToRenderCamera(scene.Camera(kFrame + 1));
    int checked = 0;
    int visible_next = 0;
    int found = 0;
    for (int y = 0; y < kHeight; y += 3) {
      for (int x = 0; x < kWidth; x += 3) {
        const auto sample = studio::DecodeSurfacePixel(now->surface.at<cv::Vec3w>(y, x));
        if (sample.part == 0) continue;
        const Eigen::Vector2f surface_uv(sample.u, sample.v);
        const auto point = studio::LocateSurfacePoint(posed_now, sample.part, surface_uv);
        ASSERT_TRUE(point);
        const auto pixel = ProjectToPixel(camera_now, point->cast<double>(), kWidth, kHeight);
        ASSERT_TRUE(pixel);
        EXPECT_NEAR(pixel->x(), x + 0.5, kReprojectionTolerancePx) << "uv " << uv;
        EXPECT_NEAR(pixel->y(), y + 0.5, kReprojectionTolerancePx) << "uv " << uv;
        ++checked;
        const auto moved = studio::LocateSurfacePoint(posed_next, sample.part, surface_uv);
        ASSERT_TRUE(moved);
        const auto target = ProjectToPixel(camera_next, moved->cast<double>(), kWidth, kHeight);
        if (!target) continue;
        const int tx = static_cast<int>(std::floor(target->x()));
        const int ty = static_cast<int>(std::floor(target->y()));
        if (tx < 0 || ty < 0 || tx >= kWidth || ty >= kHeight) continue;
        const auto there = studio::DecodeSurfacePixel(next->surface.at<cv::Vec3w>(ty, tx));
        if (there.part != sample.part) continue;
        ++visible_next;
        const auto shown = studio::LocateSurfacePoint(posed_next, there.part, {there.u, there.v});
        ASSERT_TRUE(shown);
        const double footprint =
            PixelFootprintM(scene.Camera(kFrame + 1), moved->cast<double>(), kHeight);
        if ((*shown - *moved).norm() < kTrackingToleranceFootprints * footprint) ++found;
      }
    }
    EXPECT_GT(checked, 100) << "uv " << uv;
    ASSERT_GT(visible_next, 50) << "uv " << uv;
    EXPECT_GE(found, kMinTrackedFraction * visible_next)
        << "uv " << uv << ": " << found << " of " << visible_next << " tracked points found";
  }
}

TEST(StudioModelRender, AZeroSizeFramebufferIsRefusedWithItsSize) {
  auto fb = Framebuffer::Create(testing::TestGlContext(), 0, 90);
  ASSERT_FALSE(fb);
  EXPECT_EQ(fb.error().code, ErrorCode::kInvalidArgument);
  EXPECT_NE(fb.error().message.find("0x90"), std::string::npos) << fb.error().message;
}

// Frame 8 (0.5 s: the tip bent 50 degrees) of the worm at 160 x 90 against
// tests/data/snapshots/studio/model-worm.png (tolerance: tests/support/image_compare.h;
// regenerate with SWAN_UPDATE_SNAPSHOTS=1).
TEST(StudioModelRenderSnapshot, TheWormLooksAsBefore) {
  testing::TempDir dir;
  const auto scene = WormScene(dir, true, 160, 90, 9);
  auto renderer = StudioRenderer::Create(testing::TestGlContext(), scene);
  ASSERT_TRUE(renderer) << renderer.error().message;
  auto images = (*renderer)->Render(scene.Frame(8), false);
  ASSERT_TRUE(images) << images.error().message;
  EXPECT_TRUE(testing::MatchesSnapshot(images->bgr,
                                       fs::path(SWAN_STUDIO_SNAPSHOT_DIR) / "model-worm.png",
                                       SWAN_STUDIO_SNAPSHOT_FAILURE_DIR));
}

}  // namespace
}  // namespace swan::render
