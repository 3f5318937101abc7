#include "core/studio/studio_model.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <opencv2/core.hpp>
#include <string>
#include <vector>

#include "core/common/atomic_file.h"
#include "core/studio/studio_geometry.h"
#include "core/studio/studio_scene.h"
#include "tests/core/studio/model_fixture.h"
#include "tests/support/temp_dir.h"

namespace swan::studio {
namespace {

namespace fs = std::filesystem;

// The loader's skinning against the fixture's own kinematics: both in double precision from
// float inputs.
constexpr double kSkinningToleranceUnits = 1e-5;
// Scaling and placement of the model subject are exact up to float rounding of the meshes.
constexpr double kPlacementToleranceM = 1e-4;
// A surface point located from a vertex's own (u, v) lands on that vertex, up to float rounding.
constexpr double kLocateToleranceM = 1e-4;

// Debian's assimp-testmodels, listed in packaging/debian-packages.txt.
const fs::path kAssimpModels = "/usr/share/assimp/models";

bool Contains(const std::string& text, const std::string& what) {
  return text.find(what) != std::string::npos;
}

class StudioModelTest : public ::testing::Test {
 protected:
  fs::path Worm(const testing::WormOptions& options = {}, const std::string& name = "worm.gltf") {
    const fs::path path = dir_ / name;
    EXPECT_TRUE(testing::WriteWormGltf(path, options));
    return path;
  }

  StudioParams ModelParams(const fs::path& file, int frames = 17) {
    StudioParams params;
    params.subject = StudioSubject::kModel;
    params.model_file = file.string();
    params.width_px = 160;
    params.height_px = 90;
    params.frames = frames;
    return params;
  }

  testing::TempDir dir_;
};

TEST_F(StudioModelTest, SkinnedVerticesMatchIndependentForwardKinematics) {
  auto model = LoadAnimatedModel(Worm());
  ASSERT_TRUE(model) << model.error().message;
  ASSERT_EQ(model->meshes.size(), 1U);
  const ModelMesh& mesh = model->meshes.front();
  EXPECT_TRUE(mesh.Skinned());
  EXPECT_EQ(mesh.bones.size(), 2U);
  ASSERT_EQ(model->animations.size(), 1U);
  EXPECT_EQ(model->animations[0].name, "wiggle");
  EXPECT_DOUBLE_EQ(model->animations[0].duration_s, 2.0);
  // On key frames, between them, and past the end (the animation loops).
  for (const double t : {0.0, 0.25, 0.5, 1.2, 1.5, 2.7}) {
    const auto world = ModelNodeTransforms(*model, 0, t);
    const auto posed = PoseModelMesh(mesh, world);
    ASSERT_EQ(posed.positions.size(), mesh.positions.size());
    double worst = 0.0;
    for (std::size_t v = 0; v < mesh.positions.size(); ++v) {
      const Eigen::Vector3d expected = testing::WormPointAt(mesh.positions[v].cast<double>(), t);
      worst = std::max(worst, (expected - posed.positions[v]).norm());
      EXPECT_NEAR(posed.normals[v].norm(), 1.0, 1e-9);
    }
    EXPECT_LT(worst, kSkinningToleranceUnits) << "t = " << t;
  }
  // The tip really moves: at 0.5 s the top pole leaves the y axis.
  const auto bent = PoseModelMesh(mesh, ModelNodeTransforms(*model, 0, 0.5));
  double max_x = 0.0;
  for (const auto& p : bent.positions) max_x = std::max(max_x, std::abs(p.x()));
  EXPECT_GT(max_x, 0.5);
}

TEST_F(StudioModelTest, AMissingFileIsNotFoundAndNamed) {
  auto model = LoadAnimatedModel(dir_ / "nowhere.glb");
  ASSERT_FALSE(model);
  EXPECT_EQ(model.error().code, ErrorCode::kNotFound);
  EXPECT_TRUE(Contains(model.error().message, "nowhere.glb")) << model.error().message;
}

TEST_F(StudioModelTest, AnUnsupportedFormatIsAnInvalidParameterNamingTheExtension) {
  ASSERT_TRUE(WriteFileAtomic(dir_ / "notes.txt2", std::string_view("hello")));
  auto model = LoadAnimatedModel(dir_ / "notes.txt2");
  ASSERT_FALSE(model);
  EXPECT_EQ(model.error().code, ErrorCode::kInvalidParams);
  EXPECT_TRUE(Contains(model.error().message, "notes.txt2")) << model.error().message;
  EXPECT_TRUE(Contains(model.error().message, "'.txt2'")) << model.error().message;
  EXPECT_TRUE(Contains(model.error().message, "*.gltf")) << model.error().message;
}

TEST_F(StudioModelTest, CorruptFilesAreCorruptDataQuotingAssimp) {
  const fs::path truncated = Worm({}, "full.gltf");
  auto text = ReadFileToString(truncated);
  ASSERT_TRUE(text);
  ASSERT_TRUE(
      WriteFileAtomic(dir_ / "cut.gltf", std::string_view(*text).substr(0, text->size() / 2)));
  ASSERT_TRUE(WriteFileAtomic(dir_ / "bad.dae", std::string_view("<COLLADA><not closed")));
  ASSERT_TRUE(WriteFileAtomic(dir_ / "bad.bvh", std::string_view("HIERARCHY\nROOT Hips\n{\n")));
  // A binary FBX header followed by nonsense.
  const std::string fbx =
      std::string("Kaydara FBX Binary  ") + std::string("\0\x1a\0", 3) + std::string(16, '\xff');
  ASSERT_TRUE(WriteFileAtomic(dir_ / "bad.fbx", std::string_view(fbx)));
  for (const char* name : {"cut.gltf", "bad.dae", "bad.bvh", "bad.fbx"}) {
    auto model = LoadAnimatedModel(dir_ / name);
    ASSERT_FALSE(model) << name;
    EXPECT_EQ(model.error().code, ErrorCode::kCorruptData) << name << ": " << model.error().message;
    EXPECT_TRUE(Contains(model.error().message, name)) << model.error().message;
    EXPECT_TRUE(Contains(model.error().message, "assimp says")) << model.error().message;
  }
}

TEST_F(StudioModelTest, AModelWithoutAnimationOrWithoutMeshesIsRejectedWithTheReason) {
  testing::WormOptions still;
  still.animation = false;
  auto no_animation = LoadAnimatedModel(Worm(still, "still.gltf"));
  ASSERT_FALSE(no_animation);
  EXPECT_EQ(no_animation.error().code, ErrorCode::kInvalidParams);
  EXPECT_TRUE(Contains(no_animation.error().message, "still.gltf"));
  EXPECT_TRUE(Contains(no_animation.error().message, "no animation"))
      << no_animation.error().message;

  testing::WormOptions empty;
  empty.mesh = false;
  auto no_mesh = LoadAnimatedModel(Worm(empty, "empty.gltf"));
  ASSERT_FALSE(no_mesh);
  EXPECT_EQ(no_mesh.error().code, ErrorCode::kInvalidParams);
  EXPECT_TRUE(Contains(no_mesh.error().message, "empty.gltf"));
  EXPECT_TRUE(Contains(no_mesh.error().message, "no triangle meshes")) << no_mesh.error().message;
}

TEST_F(StudioModelTest, TheModelSubjectNeedsAFileAndAPositiveSize) {
  StudioParams params;
  params.subject = StudioSubject::kModel;
  auto no_file = params.Validate();
  ASSERT_FALSE(no_file);
  EXPECT_EQ(no_file.error().code, ErrorCode::kInvalidParams);
  EXPECT_TRUE(Contains(no_file.error().message, "video.model_file"));

  params = ModelParams(Worm());
  params.width_px = 0;
  auto zero = BuildStudioScene(params);
  ASSERT_FALSE(zero);
  EXPECT_EQ(zero.error().code, ErrorCode::kInvalidParams);
  EXPECT_TRUE(Contains(zero.error().message, "video.width_px")) << zero.error().message;

  params = ModelParams(dir_ / "missing.fbx");
  auto missing = BuildStudioScene(params);
  ASSERT_FALSE(missing);
  EXPECT_EQ(missing.error().code, ErrorCode::kNotFound);
  EXPECT_TRUE(Contains(missing.error().message, "missing.fbx"));

  params = ModelParams(Worm());
  params.model_animation = 3;
  auto no_such_animation = BuildStudioScene(params);
  ASSERT_FALSE(no_such_animation);
  EXPECT_EQ(no_such_animation.error().code, ErrorCode::kInvalidParams);
  EXPECT_TRUE(Contains(no_such_animation.error().message, "'wiggle'"))
      << no_such_animation.error().message;
}

TEST_F(StudioModelTest, TheSubjectHasOnePartPerBoneIsScaledAndStandsOnTheGround) {
  for (const bool uv : {true, false}) {
    testing::WormOptions options;
    options.uv = uv;
    auto params = ModelParams(Worm(options));
    params.model_size_m = 1.5;
    auto scene = BuildStudioScene(params);
    ASSERT_TRUE(scene) << scene.error().message;
    ASSERT_EQ(scene->Parts().size(), 2U);
    EXPECT_EQ(scene->Parts()[0].name, "root_bone");
    EXPECT_EQ(scene->Parts()[1].name, "tip_bone");
    double largest = 0.0;
    double lowest = 1e9;
    for (int i = 0; i < scene->FrameCount(); ++i) {
      const PosedFrame frame = scene->Frame(i);
      ASSERT_EQ(frame.subject.size(), 2U);
      Eigen::AlignedBox3d box;
      for (std::size_t p = 0; p < frame.subject.size(); ++p) {
        const SurfaceMesh& mesh = frame.subject[p];
        EXPECT_EQ(mesh.part_id, static_cast<int>(p) + 1);
        ASSERT_EQ(mesh.positions.size(), mesh.uv.size());
        ASSERT_EQ(mesh.positions.size(), mesh.normals.size());
        for (const auto& t : mesh.uv) {
          ASSERT_GE(t.minCoeff(), 0.0F);
          ASSERT_LE(t.maxCoeff(), 1.0F);
        }
        for (const auto& p3 : mesh.positions) box.extend(p3.cast<double>());
      }
      largest = std::max(largest, box.sizes().maxCoeff());
      lowest = std::min(lowest, box.min().z());
      // Upright: the worm's length (file y) is the world's z.
      EXPECT_GT(box.sizes().z(), box.sizes().y()) << "frame " << i;
    }
    EXPECT_NEAR(largest, 1.5, kPlacementToleranceM) << "uv " << uv;
    EXPECT_NEAR(lowest, 0.0, kPlacementToleranceM) << "uv " << uv;
  }
}

TEST_F(StudioModelTest, EverySurfaceCoordinateNamesOneMaterialPointThatMovesWithTheMesh) {
  for (const bool uv : {true, false}) {
    testing::WormOptions options;
    options.uv = uv;
    auto scene = BuildStudioScene(ModelParams(Worm(options)));
    ASSERT_TRUE(scene) << scene.error().message;
    const PosedFrame rest = scene->Frame(0);
    const PosedFrame bent = scene->Frame(4);  // 0.25 s: the tip bone is half way to 50 degrees
    double moved = 0.0;
    for (std::size_t p = 0; p < rest.subject.size(); ++p) {
      const SurfaceMesh& mesh = bent.subject[p];
      for (std::size_t v = 0; v < mesh.positions.size(); v += 7) {
        const auto located = LocateSurfacePoint(bent, mesh.part_id, mesh.uv[v]);
        ASSERT_TRUE(located);
        // Poles and seam copies share a position with other (u, v); compare positions only.
        EXPECT_LT((*located - mesh.positions[v]).norm(), kLocateToleranceM)
            << "uv " << uv << " part " << mesh.part_id << " vertex " << v;
        const auto before = LocateSurfacePoint(rest, mesh.part_id, mesh.uv[v]);
        ASSERT_TRUE(before);
        moved = std::max(moved, static_cast<double>((*located - *before).norm()));
      }
    }
    EXPECT_GT(moved, 0.1) << "the tip must move between frames 0 and 4";
  }
}

TEST_F(StudioModelTest, IsDeterministicForTheSameParams) {
  const auto params = ModelParams(Worm());
  auto a = BuildStudioScene(params);
  auto b = BuildStudioScene(params);
  ASSERT_TRUE(a && b);
  ASSERT_EQ(a->Textures().size(), b->Textures().size());
  for (std::size_t t = 0; t < a->Textures().size(); ++t) {
    EXPECT_EQ(cv::norm(a->Textures()[t].bgr, b->Textures()[t].bgr, cv::NORM_INF), 0.0);
  }
  const auto fa = a->Frame(9);
  const auto fb = b->Frame(9);
  for (std::size_t p = 0; p < fa.subject.size(); ++p) {
    EXPECT_EQ(fa.subject[p].positions, fb.subject[p].positions);
  }
}

// Real files from Debian's assimp-testmodels: FBX and Collada skinned meshes and a BVH skeleton
// (assimp builds a mesh of bone pyramids for it).
TEST_F(StudioModelTest, LoadsAnimatedFbxColladaAndBvhFilesFromAssimpsTestModels) {
  struct Case {
    const char* file;
    std::size_t min_parts;
  };
  for (const Case& c : {Case{"FBX/huesitos.fbx", 5}, Case{"Collada/box_nested_animation.dae", 1},
                        Case{"BVH/01_01.bvh", 20}}) {
    const fs::path path = kAssimpModels / c.file;
    if (!fs::exists(path)) GTEST_SKIP() << path << " missing: install assimp-testmodels";
    auto params = ModelParams(path, 9);
    params.fps = 4.0;  // 2 s of motion in 9 frames
    auto scene = BuildStudioScene(params);
    ASSERT_TRUE(scene) << c.file << ": " << scene.error().message;
    EXPECT_GE(scene->Parts().size(), c.min_parts) << c.file;
    const PosedFrame first = scene->Frame(0);
    const PosedFrame later = scene->Frame(3);
    double moved = 0.0;
    for (std::size_t p = 0; p < first.subject.size(); ++p) {
      for (std::size_t v = 0; v < first.subject[p].positions.size(); ++v) {
        moved = std::max(
            moved, static_cast<double>(
                       (first.subject[p].positions[v] - later.subject[p].positions[v]).norm()));
      }
    }
    EXPECT_GT(moved, 0.02) << c.file << " does not move";
  }
}

}  // namespace
}  // namespace swan::studio
