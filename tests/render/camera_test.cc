#include "render/camera.h"

#include <gtest/gtest.h>

#include <Eigen/Geometry>
#include <cmath>
#include <limits>
#include <numbers>
#include <string>
#include <vector>

namespace swan::render {
namespace {

// The matrices are single precision; at the tens of metres used here float rounding is ~1e-5 m.
constexpr double kFloatMatrixToleranceM = 1e-4;
// Clip and NDC coordinates from float matrices, dimensionless.
constexpr double kFloatClipTolerance = 1e-4;
// ProjectToPixel works in double precision throughout.
constexpr double kPixelTolerance = 1e-6;
constexpr double kDoubleTolerance = 1e-9;
constexpr double kAngleToleranceRad = 1e-9;

struct NamedBox {
  std::string name;
  Bounds bounds;
};

std::vector<NamedBox> TestBoxes() {
  return {
      {"unit cube on the ground",
       {Eigen::Vector3d(-0.5, -0.5, 0.0), Eigen::Vector3d(0.5, 0.5, 1.0)}},
      {"single point", Bounds::Around(Eigen::Vector3d(3.0, -2.0, 5.0))},
      {"wide 200x1x50 m", {Eigen::Vector3d(-100.0, -0.5, 0.0), Eigen::Vector3d(100.0, 0.5, 50.0)}},
      {"flat 7x7 m sheet at 1 m",
       {Eigen::Vector3d(-3.5, -3.5, 1.0), Eigen::Vector3d(3.5, 3.5, 1.0)}},
      {"tall off-centre column",
       {Eigen::Vector3d(20.0, 10.0, 0.0), Eigen::Vector3d(21.0, 11.0, 40.0)}},
      {"small show high above",
       {Eigen::Vector3d(-1.0, -1.0, 80.0), Eigen::Vector3d(1.0, 1.0, 82.0)}},
  };
}

struct ImageSize {
  int width;
  int height;
};

constexpr ImageSize kImageSizes[] = {{640, 360}, {256, 256}, {360, 640}, {1000, 100}};
constexpr double kOrbitAngles[] = {0.0, 0.7, std::numbers::pi / 2.0, std::numbers::pi, -2.3, 10.0};

Eigen::Vector3d ApplyView(const Camera& camera, const Eigen::Vector3d& world) {
  const Eigen::Vector4d view = camera.ViewMatrix().cast<double>() * world.homogeneous();
  return view.head<3>();
}

double Aspect(const ImageSize& size) {
  return static_cast<double>(size.width) / static_cast<double>(size.height);
}

// Asserts that `world` lands inside the image and between the clip planes.
void ExpectInView(const Camera& camera, const Eigen::Vector3d& world, const ImageSize& size) {
  const std::optional<Eigen::Vector2d> pixel =
      ProjectToPixel(camera, world, size.width, size.height);
  ASSERT_TRUE(pixel.has_value()) << "point " << world.transpose() << " is behind the camera";
  EXPECT_GE(pixel->x(), 0.0) << "point " << world.transpose();
  EXPECT_LE(pixel->x(), size.width) << "point " << world.transpose();
  EXPECT_GE(pixel->y(), 0.0) << "point " << world.transpose();
  EXPECT_LE(pixel->y(), size.height) << "point " << world.transpose();

  const Eigen::Vector4d clip =
      (camera.ProjectionMatrix(Aspect(size)) * camera.ViewMatrix()).cast<double>() *
      world.homogeneous();
  const double ndc_z = clip.z() / clip.w();
  EXPECT_GE(ndc_z, -1.0 - kFloatClipTolerance) << "point " << world.transpose() << " is too near";
  EXPECT_LE(ndc_z, 1.0 + kFloatClipTolerance) << "point " << world.transpose() << " is too far";
}

TEST(CameraTest, ViewMatrixMapsEyeToOriginAndTargetOntoNegativeZAxis) {
  const std::vector<Camera> cameras = {
      Camera{},
      Camera{Eigen::Vector3d(3.0, -20.0, 7.0), Eigen::Vector3d(-2.0, 5.0, 12.0),
             Eigen::Vector3d(0.0, 0.0, 2.0), 60.0, 0.5, 200.0},
      Camera{Eigen::Vector3d(1.0, 2.0, 30.0), Eigen::Vector3d(1.0, 2.0, 0.0),
             Eigen::Vector3d::UnitY(), 30.0, 1.0, 100.0},
  };
  for (const Camera& camera : cameras) {
    SCOPED_TRACE("eye " + std::to_string(camera.eye.x()) + " " + std::to_string(camera.eye.y()));
    EXPECT_LT(ApplyView(camera, camera.eye).norm(), kFloatMatrixToleranceM);
    const Eigen::Vector3d target = ApplyView(camera, camera.target);
    EXPECT_NEAR(target.x(), 0.0, kFloatMatrixToleranceM);
    EXPECT_NEAR(target.y(), 0.0, kFloatMatrixToleranceM);
    EXPECT_NEAR(target.z(), -(camera.target - camera.eye).norm(), kFloatMatrixToleranceM);
  }
}

TEST(CameraTest, ViewMatrixIsARigidMotionThatKeepsUpAboveTheAxis) {
  const Camera camera{Eigen::Vector3d(3.0, -20.0, 7.0),
                      Eigen::Vector3d(-2.0, 5.0, 12.0),
                      Eigen::Vector3d::UnitZ(),
                      45.0,
                      0.1,
                      100.0};
  const Eigen::Matrix3d rotation = camera.ViewMatrix().cast<double>().topLeftCorner<3, 3>();
  EXPECT_TRUE((rotation * rotation.transpose()).isApprox(Eigen::Matrix3d::Identity(), 1e-6));
  EXPECT_NEAR(rotation.determinant(), 1.0, kFloatClipTolerance);
  EXPECT_EQ(camera.ViewMatrix().row(3), Eigen::RowVector4f(0.0F, 0.0F, 0.0F, 1.0F));
  // A point above the target (world +z) appears above the image centre (view +y).
  EXPECT_GT(ApplyView(camera, camera.target + Eigen::Vector3d::UnitZ()).y(), 0.0);
}

TEST(CameraTest, ProjectionMatrixMapsNearPlaneToMinusOneAndFarPlaneToPlusOne) {
  Camera camera;
  camera.near_m = 0.5;
  camera.far_m = 300.0;
  const Eigen::Matrix4d projection = camera.ProjectionMatrix(16.0 / 9.0).cast<double>();
  const Eigen::Vector4d near_clip = projection * Eigen::Vector4d(0.0, 0.0, -camera.near_m, 1.0);
  const Eigen::Vector4d far_clip = projection * Eigen::Vector4d(0.0, 0.0, -camera.far_m, 1.0);
  EXPECT_NEAR(near_clip.z() / near_clip.w(), -1.0, kFloatClipTolerance);
  EXPECT_NEAR(far_clip.z() / far_clip.w(), 1.0, kFloatClipTolerance);
  EXPECT_NEAR(near_clip.w(), camera.near_m, kFloatMatrixToleranceM);
}

TEST(CameraTest, ProjectionOfTheTargetLandsInTheImageCentre) {
  const Camera camera{Eigen::Vector3d(3.0, -20.0, 7.0),
                      Eigen::Vector3d(-2.0, 5.0, 12.0),
                      Eigen::Vector3d::UnitZ(),
                      50.0,
                      0.1,
                      100.0};
  for (const ImageSize size : kImageSizes) {
    const std::optional<Eigen::Vector2d> pixel =
        ProjectToPixel(camera, camera.target, size.width, size.height);
    ASSERT_TRUE(pixel.has_value());
    EXPECT_NEAR(pixel->x(), size.width / 2.0, kPixelTolerance);
    EXPECT_NEAR(pixel->y(), size.height / 2.0, kPixelTolerance);
  }
  // With an odd size the centre is the middle of the central pixel (pixel centres at +0.5).
  const std::optional<Eigen::Vector2d> odd = ProjectToPixel(camera, camera.target, 5, 3);
  ASSERT_TRUE(odd.has_value());
  EXPECT_NEAR(odd->x(), 2.5, kPixelTolerance);
  EXPECT_NEAR(odd->y(), 1.5, kPixelTolerance);
}

TEST(CameraTest, ProjectToPixelPutsTheTopLeftFrustumEdgeAtTheImageOrigin) {
  const Camera camera{Eigen::Vector3d::Zero(),
                      Eigen::Vector3d::UnitY(),
                      Eigen::Vector3d::UnitZ(),
                      60.0,
                      0.1,
                      100.0};
  const int width = 400;
  const int height = 300;
  const double depth_m = 10.0;
  const double half_height_m = depth_m * std::tan(60.0 / 2.0 * std::numbers::pi / 180.0);
  const double half_width_m = half_height_m * width / height;
  // Camera right is world +x and camera up is world +z.
  const std::optional<Eigen::Vector2d> top_left =
      ProjectToPixel(camera, Eigen::Vector3d(-half_width_m, depth_m, half_height_m), width, height);
  const std::optional<Eigen::Vector2d> bottom_right =
      ProjectToPixel(camera, Eigen::Vector3d(half_width_m, depth_m, -half_height_m), width, height);
  ASSERT_TRUE(top_left.has_value());
  ASSERT_TRUE(bottom_right.has_value());
  EXPECT_NEAR(top_left->x(), 0.0, kPixelTolerance);
  EXPECT_NEAR(top_left->y(), 0.0, kPixelTolerance);
  EXPECT_NEAR(bottom_right->x(), width, kPixelTolerance);
  EXPECT_NEAR(bottom_right->y(), height, kPixelTolerance);
}

TEST(CameraTest, ProjectToPixelRejectsPointsAtOrBehindTheEye) {
  const Camera camera{Eigen::Vector3d(0.0, -10.0, 2.0),
                      Eigen::Vector3d(0.0, 0.0, 2.0),
                      Eigen::Vector3d::UnitZ(),
                      45.0,
                      0.1,
                      100.0};
  EXPECT_FALSE(ProjectToPixel(camera, Eigen::Vector3d(0.0, -15.0, 2.0), 64, 64).has_value());
  EXPECT_FALSE(ProjectToPixel(camera, Eigen::Vector3d(5.0, -10.0, 3.0), 64, 64).has_value());
  EXPECT_FALSE(ProjectToPixel(camera, camera.eye, 64, 64).has_value());
  EXPECT_TRUE(ProjectToPixel(camera, Eigen::Vector3d(0.0, -9.0, 2.0), 64, 64).has_value());
}

TEST(BoundsTest, HelpersDescribeTheBox) {
  Bounds box = Bounds::Around(Eigen::Vector3d(1.0, 2.0, 3.0));
  EXPECT_TRUE(box.IsValid());
  EXPECT_EQ(box.Radius(), 0.0);
  box.Extend(Eigen::Vector3d(-1.0, 4.0, 3.0));
  EXPECT_EQ(box.min, Eigen::Vector3d(-1.0, 2.0, 3.0));
  EXPECT_EQ(box.max, Eigen::Vector3d(1.0, 4.0, 3.0));
  EXPECT_EQ(box.Center(), Eigen::Vector3d(0.0, 3.0, 3.0));
  EXPECT_EQ(box.Size(), Eigen::Vector3d(2.0, 2.0, 0.0));
  EXPECT_NEAR(box.Radius(), std::sqrt(2.0), kDoubleTolerance);
  for (const Eigen::Vector3d& corner : box.Corners()) {
    EXPECT_TRUE(box.Contains(corner));
    EXPECT_NEAR((corner - box.Center()).norm(), box.Radius(), kDoubleTolerance);
  }
  EXPECT_EQ(box.Corners()[0], box.min);
  EXPECT_EQ(box.Corners()[7], box.max);
  EXPECT_EQ(box.Corners()[1], Eigen::Vector3d(1.0, 2.0, 3.0));
  EXPECT_FALSE(box.Contains(Eigen::Vector3d(0.0, 3.0, 3.5)));
}

TEST(BoundsTest, InvertedOrNonFiniteBoxesAreInvalid) {
  EXPECT_FALSE((Bounds{Eigen::Vector3d(1.0, 0.0, 0.0), Eigen::Vector3d(0.0, 1.0, 1.0)}.IsValid()));
  const double nan = std::numeric_limits<double>::quiet_NaN();
  EXPECT_FALSE((Bounds{Eigen::Vector3d(nan, 0.0, 0.0), Eigen::Vector3d(1.0, 1.0, 1.0)}.IsValid()));
  const double inf = std::numeric_limits<double>::infinity();
  EXPECT_FALSE((Bounds{Eigen::Vector3d(0.0, 0.0, 0.0), Eigen::Vector3d(inf, 1.0, 1.0)}.IsValid()));
}

TEST(PresetCameraTest, EveryPresetShowsEveryCornerOfTheBoxInsideTheImage) {
  for (const NamedBox& box : TestBoxes()) {
    for (const ImageSize size : kImageSizes) {
      for (const CameraPreset preset : kAllCameraPresets) {
        for (const double angle : kOrbitAngles) {
          SCOPED_TRACE(box.name + ", " + std::to_string(size.width) + "x" +
                       std::to_string(size.height) + ", " + std::string(CameraPresetName(preset)) +
                       ", angle " + std::to_string(angle));
          const Camera camera = PresetCamera(preset, box.bounds, Aspect(size), angle);
          for (const Eigen::Vector3d& corner : box.bounds.Corners()) {
            ExpectInView(camera, corner, size);
          }
          ExpectInView(camera, box.bounds.Center(), size);
        }
      }
    }
  }
}

TEST(PresetCameraTest, DegenerateBoxStillGivesAValidCamera) {
  const Bounds point = Bounds::Around(Eigen::Vector3d(3.0, -2.0, 5.0));
  for (const CameraPreset preset : kAllCameraPresets) {
    SCOPED_TRACE(std::string(CameraPresetName(preset)));
    const Camera camera = PresetCamera(preset, point, 1.5);
    EXPECT_TRUE(camera.eye.allFinite());
    EXPECT_GT((camera.eye - camera.target).norm(), 0.5);
    EXPECT_GT(camera.near_m, 0.0);
    EXPECT_GT(camera.far_m, camera.near_m);
    EXPECT_TRUE(camera.ViewMatrix().allFinite());
    EXPECT_TRUE(camera.ProjectionMatrix(1.5).allFinite());
  }
}

TEST(PresetCameraTest, AudienceStandsAtNegativeYAndSeesXToTheRightAndZUp) {
  const ImageSize size{640, 360};
  for (const NamedBox& box : TestBoxes()) {
    SCOPED_TRACE(box.name);
    const Camera camera = PresetCamera(CameraPreset::kAudience, box.bounds, Aspect(size));
    EXPECT_LT(camera.eye.y(), box.bounds.min.y());
    EXPECT_NEAR(camera.eye.z(), 1.7, kDoubleTolerance);
    EXPECT_NEAR(camera.eye.x(), box.bounds.Center().x(), kDoubleTolerance);

    const Eigen::Vector3d center = box.bounds.Center();
    const auto at_center = ProjectToPixel(camera, center, size.width, size.height);
    const auto toward_x =
        ProjectToPixel(camera, center + Eigen::Vector3d::UnitX(), size.width, size.height);
    const auto toward_z =
        ProjectToPixel(camera, center + Eigen::Vector3d::UnitZ(), size.width, size.height);
    ASSERT_TRUE(at_center && toward_x && toward_z);
    EXPECT_GT(toward_x->x(), at_center->x());
    EXPECT_NEAR(toward_x->y(), at_center->y(), kPixelTolerance);
    EXPECT_LT(toward_z->y(), at_center->y());
    EXPECT_NEAR(toward_z->x(), at_center->x(), kPixelTolerance);
  }
}

TEST(PresetCameraTest, TopLooksStraightDownAndSeesXToTheRightAndYUp) {
  const ImageSize size{640, 360};
  for (const NamedBox& box : TestBoxes()) {
    SCOPED_TRACE(box.name);
    const Camera camera = PresetCamera(CameraPreset::kTop, box.bounds, Aspect(size));
    EXPECT_GT(camera.eye.z(), box.bounds.max.z());
    const Eigen::Vector3d forward = (camera.target - camera.eye).normalized();
    EXPECT_NEAR(forward.z(), -1.0, kDoubleTolerance);

    const Eigen::Vector3d center = box.bounds.Center();
    const auto at_center = ProjectToPixel(camera, center, size.width, size.height);
    const auto toward_x =
        ProjectToPixel(camera, center + Eigen::Vector3d::UnitX(), size.width, size.height);
    const auto toward_y =
        ProjectToPixel(camera, center + Eigen::Vector3d::UnitY(), size.width, size.height);
    ASSERT_TRUE(at_center && toward_x && toward_y);
    EXPECT_GT(toward_x->x(), at_center->x());
    EXPECT_NEAR(toward_x->y(), at_center->y(), kPixelTolerance);
    EXPECT_LT(toward_y->y(), at_center->y());
    EXPECT_NEAR(toward_y->x(), at_center->x(), kPixelTolerance);
  }
}

TEST(PresetCameraTest, OrbitCirclesTheCentreAtTwentyDegreesElevation) {
  const Bounds box{Eigen::Vector3d(-10.0, -5.0, 0.0), Eigen::Vector3d(10.0, 5.0, 20.0)};
  const Eigen::Vector3d center = box.Center();
  const double distance_m = (PresetCamera(CameraPreset::kOrbit, box, 1.5, 0.0).eye - center).norm();
  for (const double angle : kOrbitAngles) {
    SCOPED_TRACE("angle " + std::to_string(angle));
    const Camera camera = PresetCamera(CameraPreset::kOrbit, box, 1.5, angle);
    const Eigen::Vector3d offset = camera.eye - center;
    EXPECT_NEAR(offset.norm(), distance_m, kDoubleTolerance * distance_m);
    EXPECT_NEAR(std::asin(offset.z() / offset.norm()), 20.0 * std::numbers::pi / 180.0,
                kAngleToleranceRad);
    EXPECT_LT((camera.target - center).norm(), kDoubleTolerance);
  }
  const Camera front = PresetCamera(CameraPreset::kOrbit, box, 1.5, 0.0);
  EXPECT_LT(front.eye.y(), center.y());
  EXPECT_NEAR(front.eye.x(), center.x(), kDoubleTolerance);
  const Camera side = PresetCamera(CameraPreset::kOrbit, box, 1.5, std::numbers::pi / 2.0);
  EXPECT_GT(side.eye.x(), center.x());
  EXPECT_NEAR(side.eye.y(), center.y(), kDoubleTolerance * distance_m);
}

TEST(CameraPresetNameTest, EveryPresetNameParsesBackToItsPreset) {
  for (const CameraPreset preset : kAllCameraPresets) {
    const Expected<CameraPreset> parsed = ParseCameraPreset(CameraPresetName(preset));
    ASSERT_TRUE(parsed.has_value()) << CameraPresetName(preset);
    EXPECT_EQ(*parsed, preset);
  }
  EXPECT_EQ(CameraPresetName(CameraPreset::kAudience), "audience");
  EXPECT_EQ(CameraPresetName(CameraPreset::kTop), "top");
  EXPECT_EQ(CameraPresetName(CameraPreset::kOrbit), "orbit");
}

TEST(CameraPresetNameTest, UnknownPresetNameYieldsAnErrorListingTheValidNames) {
  for (const std::string_view name : {"side", "", "Top", "audience "}) {
    const Expected<CameraPreset> parsed = ParseCameraPreset(name);
    ASSERT_FALSE(parsed.has_value()) << '"' << name << '"';
    EXPECT_EQ(parsed.error().code, ErrorCode::kInvalidArgument);
    EXPECT_NE(parsed.error().message.find("audience, top, orbit"), std::string::npos)
        << parsed.error().message;
    EXPECT_NE(parsed.error().message.find('"' + std::string(name) + '"'), std::string::npos)
        << parsed.error().message;
  }
}

}  // namespace
}  // namespace swan::render
