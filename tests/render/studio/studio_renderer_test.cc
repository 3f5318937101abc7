#include "render/studio/studio_renderer.h"

#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <opencv2/core.hpp>
#include <string>
#include <vector>

#include "core/studio/studio_ground_truth.h"
#include "core/studio/studio_scene.h"
#include "tests/render/gl/gl_test_env.h"
#include "tests/support/image_compare.h"
#include "tests/support/temp_dir.h"

namespace swan::render {
namespace {

namespace fs = std::filesystem;

// Projecting the material point a pixel shows lands within this many pixels of that pixel's
// centre: the surface coordinates are quantised to 1/65535 and drawn in single precision.
constexpr double kReprojectionTolerancePx = 0.75;
// A tracked point is "found" in the next frame when the surface shown at its projected pixel is
// within this many pixel footprints of it (the rasteriser samples the pixel centre, the tracked
// point lies anywhere in the pixel).
constexpr double kTrackingToleranceFootprints = 1.5;
// Fraction of tracked points, visible in both frames, that must be found (self-occlusion and
// part boundaries account for the rest).
constexpr double kMinTrackedFraction = 0.9;

studio::StudioScene SmallScene(const std::string& clip, int width, int height, int frames) {
  auto params = studio::StudioClipParams(clip);
  EXPECT_TRUE(params) << clip;
  params->width_px = width;
  params->height_px = height;
  params->frames = frames;
  auto scene = studio::BuildStudioScene(*params);
  EXPECT_TRUE(scene) << (scene ? "" : scene.error().message);
  return *scene;
}

std::unique_ptr<StudioRenderer> MakeRenderer(const studio::StudioScene& scene) {
  auto renderer = StudioRenderer::Create(testing::TestGlContext(), scene);
  EXPECT_TRUE(renderer) << (renderer ? "" : renderer.error().message);
  return renderer ? std::move(*renderer) : nullptr;
}

// The world size of one pixel at the depth of `point`.
double PixelFootprintM(const studio::StudioCamera& camera, const Eigen::Vector3d& point,
                       int height) {
  const double depth = (point - camera.eye).dot((camera.target - camera.eye).normalized());
  return depth * 2.0 * std::tan(0.5 * camera.vertical_fov_deg * M_PI / 180.0) / height;
}

TEST(StudioRenderer, TheMaskIsExactlyTheSupportOfTheSurfaceMap) {
  for (const char* clip : {"dancer", "horse-gallop", "whale-breach-cluttered", "bird-flap"}) {
    const auto scene = SmallScene(clip, 160, 90, 41);
    auto renderer = MakeRenderer(scene);
    ASSERT_TRUE(renderer);
    for (const int frame : {0, 20, 40}) {
      auto images = renderer->Render(scene.Frame(frame));
      ASSERT_TRUE(images) << images.error().message;
      ASSERT_EQ(images->bgr.type(), CV_8UC3);
      ASSERT_EQ(images->mask.size(), images->bgr.size());
      ASSERT_EQ(images->surface.type(), CV_16UC3);
      int covered = 0;
      for (int y = 0; y < 90; ++y) {
        for (int x = 0; x < 160; ++x) {
          const auto sample = studio::DecodeSurfacePixel(images->surface.at<cv::Vec3w>(y, x));
          const bool subject = images->mask.at<unsigned char>(y, x) == 255;
          ASSERT_EQ(subject, sample.part > 0)
              << clip << " frame " << frame << " at " << x << "," << y;
          ASSERT_TRUE(images->mask.at<unsigned char>(y, x) == 0 || subject);
          ASSERT_LE(sample.part, static_cast<int>(scene.Parts().size()));
          covered += subject ? 1 : 0;
        }
      }
      // The whale is still below the water in frame 0; everything else is in view.
      if (std::string(clip).rfind("whale", 0) == 0 && frame == 0) {
        EXPECT_EQ(covered, 0) << clip;
      } else {
        EXPECT_GT(covered, 40) << clip << " frame " << frame;
      }
    }
  }
}

TEST(StudioRenderer, ASurfacePointsProjectionMovesWithTheRenderedPixel) {
  for (const char* clip : {"horse-gallop", "dancer", "whale-breach"}) {
    constexpr int kWidth = 320;
    constexpr int kHeight = 180;
    const auto scene = SmallScene(clip, kWidth, kHeight, 24);
    auto renderer = MakeRenderer(scene);
    ASSERT_TRUE(renderer);
    constexpr int kFrame = 20;
    const studio::PosedFrame posed_now = scene.Frame(kFrame);
    const studio::PosedFrame posed_next = scene.Frame(kFrame + 1);
    auto now = renderer->Render(posed_now);
    auto next = renderer->Render(posed_next);
    ASSERT_TRUE(now && next);
    const Camera camera_now = ToRenderCamera(scene.Camera(kFrame));
    const auto& truth_next = scene.Camera(kFrame + 1);
    const Camera camera_next = ToRenderCamera(truth_next);
    int checked = 0;
    int visible_next = 0;
    int found = 0;
    // Every fourth pixel of the subject.
    for (int y = 0; y < kHeight; y += 4) {
      for (int x = 0; x < kWidth; x += 4) {
        const auto sample = studio::DecodeSurfacePixel(now->surface.at<cv::Vec3w>(y, x));
        if (sample.part == 0) continue;
        const Eigen::Vector2f uv(sample.u, sample.v);
        // The point this pixel shows projects back onto the pixel.
        const auto point = studio::LocateSurfacePoint(posed_now, sample.part, uv);
        ASSERT_TRUE(point);
        const auto pixel = ProjectToPixel(camera_now, point->cast<double>(), kWidth, kHeight);
        ASSERT_TRUE(pixel);
        // Core's projection for scoring agrees with the renderer's camera.
        const auto core_pixel =
            studio::ProjectToImage(posed_now.camera, point->cast<double>(), kWidth, kHeight);
        ASSERT_TRUE(core_pixel);
        EXPECT_LT((*core_pixel - *pixel).norm(), 1e-6);
        EXPECT_NEAR(pixel->x(), x + 0.5, kReprojectionTolerancePx) << clip;
        EXPECT_NEAR(pixel->y(), y + 0.5, kReprojectionTolerancePx) << clip;
        ++checked;
        // One frame later the same material point is where the renderer draws it.
        const auto moved = studio::LocateSurfacePoint(posed_next, sample.part, uv);
        ASSERT_TRUE(moved);
        const auto target = ProjectToPixel(camera_next, moved->cast<double>(), kWidth, kHeight);
        if (!target) continue;
        const int tx = static_cast<int>(std::floor(target->x()));
        const int ty = static_cast<int>(std::floor(target->y()));
        if (tx < 0 || ty < 0 || tx >= kWidth || ty >= kHeight) continue;
        const auto there = studio::DecodeSurfacePixel(next->surface.at<cv::Vec3w>(ty, tx));
        if (there.part != sample.part) continue;  // occluded by another part, or off its edge
        ++visible_next;
        const auto shown = studio::LocateSurfacePoint(posed_next, there.part, {there.u, there.v});
        ASSERT_TRUE(shown);
        const double footprint = PixelFootprintM(truth_next, moved->cast<double>(), kHeight);
        if ((*shown - *moved).norm() < kTrackingToleranceFootprints * footprint) ++found;
      }
    }
    EXPECT_GT(checked, 50) << clip;
    ASSERT_GT(visible_next, 30) << clip;
    EXPECT_GE(found, kMinTrackedFraction * visible_next)
        << clip << ": " << found << " of " << visible_next << " tracked points found";
  }
}

TEST(StudioRenderer, RendersAWholeClipWithProgressAndSavesItsGroundTruth) {
  const auto scene = SmallScene("bird-flap", 64, 36, 5);
  std::vector<double> reported;
  const Progress progress([&](double fraction, std::string_view) { reported.push_back(fraction); },
                          CancelToken());
  auto clip = RenderStudioClip(testing::TestGlContext(), scene, progress);
  ASSERT_TRUE(clip) << clip.error().message;
  EXPECT_EQ(clip->video.FrameCount(), 5);
  EXPECT_EQ(clip->video.Width(), 64);
  EXPECT_DOUBLE_EQ(clip->video.Fps(), 16.0);
  EXPECT_EQ(clip->truth.FrameCount(), 5);
  EXPECT_EQ(clip->truth.surface.size(), 5U);
  EXPECT_EQ(clip->truth.cameras.size(), 5U);
  ASSERT_FALSE(reported.empty());
  EXPECT_DOUBLE_EQ(reported.back(), 1.0);

  testing::TempDir dir;
  ASSERT_TRUE(studio::SaveStudioClip(*clip, dir / "clip"));
  auto loaded = studio::LoadStudioClip(dir / "clip");
  ASSERT_TRUE(loaded) << loaded.error().message;
  EXPECT_EQ(cv::norm(loaded->video.Frame(3), clip->video.Frame(3), cv::NORM_INF), 0.0);
  EXPECT_EQ(cv::norm(loaded->truth.surface[3], clip->truth.surface[3], cv::NORM_INF), 0.0);
  EXPECT_EQ(loaded->truth.parts.size(), scene.Parts().size());
}

TEST(StudioRenderer, StopsWhenCancelled) {
  const auto scene = SmallScene("bird-flap", 32, 18, 20);
  CancelToken token;
  int frames = 0;
  const Progress progress(
      [&](double, std::string_view) {
        if (++frames == 3) token.Cancel();
      },
      token);
  auto clip = RenderStudioClip(testing::TestGlContext(), scene, progress);
  ASSERT_FALSE(clip);
  EXPECT_EQ(clip.error().code, ErrorCode::kCancelled);
}

TEST(StudioRenderer, EveryClipIsDeterministic) {
  const auto scene = SmallScene("boxer-cluttered", 96, 54, 3);
  auto renderer = MakeRenderer(scene);
  ASSERT_TRUE(renderer);
  auto a = renderer->Render(scene.Frame(2));
  auto b = renderer->Render(scene.Frame(2));
  ASSERT_TRUE(a && b);
  EXPECT_EQ(cv::norm(a->bgr, b->bgr, cv::NORM_INF), 0.0);
  EXPECT_EQ(cv::norm(a->surface, b->surface, cv::NORM_INF), 0.0);
}

// Snapshots at 160 x 90 of frame 20 of each subject's clip, against the references in
// tests/data/snapshots/studio (tolerance: tests/support/image_compare.h; regenerate with
// SWAN_UPDATE_SNAPSHOTS=1).
TEST(StudioRendererSnapshot, EachSubjectLooksAsBefore) {
  for (const char* clip : {"dancer", "boxer", "horse-gallop", "whale-breach", "bird-flap"}) {
    const auto scene = SmallScene(clip, 160, 90, 21);
    auto renderer = MakeRenderer(scene);
    ASSERT_TRUE(renderer);
    auto images = renderer->Render(scene.Frame(20), false);
    ASSERT_TRUE(images) << images.error().message;
    EXPECT_TRUE(images->surface.empty());
    EXPECT_TRUE(testing::MatchesSnapshot(
        images->bgr, fs::path(SWAN_STUDIO_SNAPSHOT_DIR) / (std::string(clip) + ".png"),
        SWAN_STUDIO_SNAPSHOT_FAILURE_DIR));
  }
}

}  // namespace
}  // namespace swan::render
