#include "core/studio/studio_scene.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <opencv2/core.hpp>
#include <opencv2/imgproc.hpp>
#include <string>
#include <vector>

#include "core/studio/studio_geometry.h"

namespace swan::studio {
namespace {

// Mesh normals are unit vectors up to float rounding.
constexpr float kUnitTolerance = 1e-4F;
// The humanoid is scaled to 1.72 m from sole to crown; a standing frame measures within this.
constexpr double kBodyHeightToleranceM = 0.12;
// How far a sole may dip below the ground: the placement uses the ankle and toe joints, the shoe
// around them reaches a few millimetres further.
constexpr double kGroundToleranceM = 0.01;
// The whale must show a visible area of at least this fraction of the picture at its apex.
constexpr double kWhalePeakAreaFraction = 0.03;

StudioParams SmallClip(const std::string& name, int frames = 81) {
  auto params = StudioClipParams(name);
  EXPECT_TRUE(params) << name;
  params->width_px = 320;
  params->height_px = 180;
  params->frames = frames;
  return *params;
}

StudioScene Build(const StudioParams& params) {
  auto scene = BuildStudioScene(params);
  EXPECT_TRUE(scene) << (scene ? "" : scene.error().message);
  return *scene;
}

int PartId(const StudioScene& scene, const std::string& name) {
  for (const auto& part : scene.Parts()) {
    if (part.name == name) return part.id;
  }
  ADD_FAILURE() << "no part " << name;
  return 0;
}

Eigen::Vector3d MeanVertex(const SurfaceMesh& mesh) {
  Eigen::Vector3d sum = Eigen::Vector3d::Zero();
  for (const auto& p : mesh.positions) sum += p.cast<double>();
  return sum / static_cast<double>(mesh.positions.size());
}

// A pinhole projection written for this test: pixel x right, y down, origin top-left.
std::optional<cv::Point2f> Project(const StudioCamera& camera, const Eigen::Vector3d& p, int width,
                                   int height) {
  const Eigen::Vector3d f = (camera.target - camera.eye).normalized();
  const Eigen::Vector3d r = f.cross(camera.up).normalized();
  const Eigen::Vector3d u = r.cross(f);
  const Eigen::Vector3d d = p - camera.eye;
  const double depth = d.dot(f);
  if (depth <= camera.near_m) return std::nullopt;
  const double focal = 0.5 * height / std::tan(0.5 * camera.vertical_fov_deg * M_PI / 180.0);
  return cv::Point2f(static_cast<float>(0.5 * width + focal * d.dot(r) / depth),
                     static_cast<float>(0.5 * height - focal * d.dot(u) / depth));
}

// The image area covered by the subject above the plane z = 0, rasterised on the CPU.
int AreaAboveWater(const StudioScene& scene, int frame) {
  const PosedFrame posed = scene.Frame(frame);
  cv::Mat mask = cv::Mat::zeros(scene.Height(), scene.Width(), CV_8UC1);
  for (const auto& mesh : posed.subject) {
    for (std::size_t t = 0; t + 2 < mesh.indices.size(); t += 3) {
      std::vector<Eigen::Vector3d> polygon;
      for (int k = 0; k < 3; ++k) {
        polygon.push_back(
            mesh.positions[mesh.indices[t + static_cast<std::size_t>(k)]].cast<double>());
      }
      // Clip against z >= 0 (Sutherland-Hodgman with one plane).
      std::vector<Eigen::Vector3d> clipped;
      for (std::size_t i = 0; i < polygon.size(); ++i) {
        const Eigen::Vector3d& a = polygon[i];
        const Eigen::Vector3d& b = polygon[(i + 1) % polygon.size()];
        if (a.z() >= 0.0) clipped.push_back(a);
        if ((a.z() >= 0.0) != (b.z() >= 0.0)) {
          const double s = a.z() / (a.z() - b.z());
          clipped.push_back(a + s * (b - a));
        }
      }
      if (clipped.size() < 3) continue;
      std::vector<cv::Point> points;
      bool visible = true;
      for (const auto& p : clipped) {
        const auto pixel = Project(posed.camera, p, scene.Width(), scene.Height());
        if (!pixel) {
          visible = false;
          break;
        }
        points.emplace_back(static_cast<int>(std::lround(pixel->x * 16.0F)),
                            static_cast<int>(std::lround(pixel->y * 16.0F)));
      }
      if (visible) cv::fillConvexPoly(mask, points, cv::Scalar(255), cv::LINE_8, 4);
    }
  }
  return cv::countNonZero(mask);
}

TEST(StudioParams, DefaultsAreValidAndRoundTripThroughTheTable) {
  const StudioParams defaults;
  EXPECT_TRUE(defaults.Validate());
  EXPECT_EQ(StudioParamTable().Group(), "video");
  auto round = StudioParamTable().FromJson(StudioParamTable().ToJson(defaults));
  ASSERT_TRUE(round) << round.error().message;
  EXPECT_EQ(round->width_px, 1280);
  EXPECT_EQ(round->height_px, 720);
  EXPECT_EQ(round->frames, 81);
  EXPECT_DOUBLE_EQ(round->fps, 16.0);
  auto custom = StudioParamTable().FromJson(
      {{"subject", "horse"}, {"background", "cluttered"}, {"camera", "static"}});
  ASSERT_TRUE(custom) << custom.error().message;
  EXPECT_EQ(custom->subject, StudioSubject::kHorse);
  EXPECT_EQ(custom->background, StudioBackground::kCluttered);
  EXPECT_EQ(custom->camera, StudioCameraMode::kStatic);
}

TEST(StudioParams, RejectsOddSizesUnknownColoursAndAMissingMocapName) {
  StudioParams params;
  params.width_px = 641;
  EXPECT_FALSE(params.Validate());
  params = StudioParams{};
  params.colors = "red and plaid";
  auto bad = params.Validate();
  ASSERT_FALSE(bad);
  EXPECT_EQ(bad.error().code, ErrorCode::kInvalidParams);
  EXPECT_NE(bad.error().message.find("plaid"), std::string::npos);
  params = StudioParams{};
  params.subject = StudioSubject::kHumanoid;
  params.mocap_file.clear();
  EXPECT_FALSE(params.Validate());
}

TEST(StudioParams, ParsesColourWordsWithModifiers) {
  auto colors = ParseStudioColors("light blue, Black and white");
  ASSERT_TRUE(colors) << colors.error().message;
  ASSERT_EQ(colors->size(), 3U);
  EXPECT_GT((*colors)[0].z(), (*colors)[0].x());
  EXPECT_LT((*colors)[1].norm(), 0.2F);
  EXPECT_FALSE(ParseStudioColors("dark"));
  EXPECT_TRUE(ParseStudioColors("")->empty());
}

TEST(StudioClips, EveryNamedClipExistsAndBuilds) {
  const auto names = StudioClipNames();
  for (const char* expected :
       {"horse-gallop", "whale-breach", "dancer", "boxer", "bird-flap", "horse-gallop-cluttered",
        "whale-breach-cluttered", "dancer-cluttered", "boxer-cluttered", "bird-flap-cluttered"}) {
    EXPECT_NE(std::find(names.begin(), names.end(), expected), names.end()) << expected;
  }
  for (const auto& name : names) {
    auto params = StudioClipParams(name);
    ASSERT_TRUE(params) << name;
    EXPECT_EQ(params->background == StudioBackground::kCluttered,
              name.find("-cluttered") != std::string::npos);
    const StudioScene scene = Build(SmallClip(name, 9));
    EXPECT_FALSE(scene.Parts().empty()) << name;
    EXPECT_EQ(scene.FrameCount(), 9);
  }
  EXPECT_EQ(StudioClipParams("dancer")->mocap_file, "01_01.bvh");
  EXPECT_EQ(StudioClipParams("boxer")->mocap_file, "Boxing_Toes.bvh");
  auto unknown = StudioClipParams("unicorn-prance");
  ASSERT_FALSE(unknown);
  EXPECT_NE(unknown.error().message.find("horse-gallop"), std::string::npos);
}

TEST(StudioScene, AMissingMocapFileIsNotFoundAndNamed) {
  StudioParams params = SmallClip("dancer", 3);
  params.mocap_file = "no_such_take.bvh";
  auto scene = BuildStudioScene(params);
  ASSERT_FALSE(scene);
  EXPECT_EQ(scene.error().code, ErrorCode::kNotFound);
  EXPECT_NE(scene.error().message.find("no_such_take.bvh"), std::string::npos);
}

TEST(StudioScene, MeshesAreWellFormedGridsWithPartIdsInOrder) {
  for (const char* clip : {"dancer", "boxer", "horse-gallop", "whale-breach", "bird-flap"}) {
    const StudioScene scene = Build(SmallClip(clip, 5));
    const PosedFrame frame = scene.Frame(4);
    ASSERT_EQ(frame.subject.size(), scene.Parts().size()) << clip;
    for (std::size_t p = 0; p < frame.subject.size(); ++p) {
      const SurfaceMesh& mesh = frame.subject[p];
      EXPECT_EQ(mesh.part_id, static_cast<int>(p) + 1) << clip;
      EXPECT_EQ(static_cast<int>(mesh.positions.size()), mesh.grid_rows * mesh.grid_cols);
      ASSERT_EQ(mesh.normals.size(), mesh.positions.size());
      ASSERT_EQ(mesh.uv.size(), mesh.positions.size());
      for (std::size_t i = 0; i < mesh.positions.size(); ++i) {
        EXPECT_TRUE(mesh.positions[i].allFinite());
        EXPECT_NEAR(mesh.normals[i].norm(), 1.0F, kUnitTolerance);
        EXPECT_GE(mesh.uv[i].minCoeff(), 0.0F);
        EXPECT_LE(mesh.uv[i].maxCoeff(), 1.0F);
      }
      for (const auto index : mesh.indices) EXPECT_LT(index, mesh.positions.size());
      EXPECT_GE(mesh.texture, 0);
      EXPECT_LT(mesh.texture, static_cast<int>(scene.Textures().size()));
    }
  }
}

TEST(StudioScene, IsDeterministicForTheSameParams) {
  const StudioParams params = SmallClip("horse-gallop-cluttered", 4);
  const StudioScene a = Build(params);
  const StudioScene b = Build(params);
  ASSERT_EQ(a.Textures().size(), b.Textures().size());
  for (std::size_t t = 0; t < a.Textures().size(); ++t) {
    EXPECT_EQ(cv::norm(a.Textures()[t].bgr, b.Textures()[t].bgr, cv::NORM_INF), 0.0);
  }
  const PosedFrame fa = a.Frame(3);
  const PosedFrame fb = b.Frame(3);
  for (std::size_t p = 0; p < fa.subject.size(); ++p) {
    EXPECT_EQ(fa.subject[p].positions, fb.subject[p].positions);
  }
  EXPECT_EQ(a.SetMeshes().size(), b.SetMeshes().size());
}

TEST(StudioScene, SurfacePointsSitOnTheMeshTriangles) {
  const StudioScene scene = Build(SmallClip("dancer", 3));
  const PosedFrame frame = scene.Frame(2);
  const SurfaceMesh& mesh = frame.subject[0];
  // A vertex maps to itself.
  const std::size_t vertex = static_cast<std::size_t>(5 * mesh.grid_cols + 7);
  auto at_vertex = scene.SurfacePoint(2, mesh.part_id, mesh.uv[vertex]);
  ASSERT_TRUE(at_vertex);
  EXPECT_LT((*at_vertex - mesh.positions[vertex]).norm(), 1e-5F);
  // Inside a cell below its diagonal: the point of triangle (a, b, c) with the same affine (u, v).
  const std::size_t a = vertex;
  const std::size_t b = vertex + 1;
  const std::size_t c = vertex + static_cast<std::size_t>(mesh.grid_cols) + 1;
  const Eigen::Vector3f weights(0.5F, 0.3F, 0.2F);
  const Eigen::Vector2f uv =
      weights[0] * mesh.uv[a] + weights[1] * mesh.uv[b] + weights[2] * mesh.uv[c];
  const Eigen::Vector3f expected = weights[0] * mesh.positions[a] + weights[1] * mesh.positions[b] +
                                   weights[2] * mesh.positions[c];
  auto inside = scene.SurfacePoint(2, mesh.part_id, uv);
  ASSERT_TRUE(inside);
  EXPECT_LT((*inside - expected).norm(), 1e-4F);
  EXPECT_FALSE(scene.SurfacePoint(2, 999, uv));
}

TEST(StudioScene, HumanoidsAreHumanSizedAndStandOnTheGround) {
  for (const char* clip : {"dancer", "boxer"}) {
    const StudioScene scene = Build(SmallClip(clip));
    double lowest = 1e9;
    double tallest = 0.0;
    for (int i = 0; i < scene.FrameCount(); i += 2) {
      Eigen::AlignedBox3d box;
      for (const auto& mesh : scene.Frame(i).subject) {
        for (const auto& p : mesh.positions) box.extend(p.cast<double>());
      }
      lowest = std::min(lowest, box.min().z());
      tallest = std::max(tallest, box.sizes().z());
    }
    EXPECT_GT(lowest, -kGroundToleranceM) << clip;
    EXPECT_LT(lowest, 0.05) << clip;
    if (std::string(clip) == "boxer") {
      // The boxer stays on his feet, in a guard that costs a few centimetres of height.
      EXPECT_NEAR(tallest, 1.72, kBodyHeightToleranceM);
    }
    EXPECT_EQ(scene.Parts().front().name, "torso");
    EXPECT_GT(PartId(scene, "left_hand"), 0);
    EXPECT_GT(PartId(scene, "right_foot"), 0);
  }
}

TEST(StudioScene, TheWhalesVisibleAreaGrowsFromZero) {
  const StudioScene scene = Build(SmallClip("whale-breach"));
  std::vector<int> areas;
  for (int i = 0; i < scene.FrameCount(); ++i) areas.push_back(AreaAboveWater(scene, i));
  EXPECT_EQ(areas[0], 0) << "the whale must start below the water";
  const auto first = std::find_if(areas.begin(), areas.end(), [](int a) { return a > 0; });
  ASSERT_NE(first, areas.end());
  const int emerge = static_cast<int>(first - areas.begin());
  EXPECT_LE(emerge, 8) << "the whale should break the surface within half a second";
  // Growing while it rises: every frame of the next second shows more than the one before.
  for (int i = emerge + 1; i < emerge + 16; ++i) {
    EXPECT_GT(areas[static_cast<std::size_t>(i)], areas[static_cast<std::size_t>(i - 1)])
        << "frame " << i;
  }
  const int peak = *std::max_element(areas.begin(), areas.end());
  EXPECT_GT(peak, kWhalePeakAreaFraction * scene.Width() * scene.Height());
}

TEST(StudioScene, TheHorsesLegsCrossEachOther) {
  const StudioScene scene = Build(SmallClip("horse-gallop"));
  // Minimum number of times the left and right hooves of a pair swap which is ahead: twice per
  // stride, and the clip holds about ten strides.
  constexpr int kMinCrossings = 10;
  const std::pair<const char*, const char*> pairs[] = {{"left_fore_hoof", "right_fore_hoof"},
                                                       {"left_hind_hoof", "right_hind_hoof"}};
  for (const auto& [a, b] : pairs) {
    const int ia = PartId(scene, a);
    const int ib = PartId(scene, b);
    int sign_changes = 0;
    double previous = 0.0;
    for (int i = 0; i < scene.FrameCount(); ++i) {
      const PosedFrame frame = scene.Frame(i);
      // Along the direction of travel (+x): which hoof is ahead.
      const double ahead = MeanVertex(frame.subject[static_cast<std::size_t>(ia - 1)]).x() -
                           MeanVertex(frame.subject[static_cast<std::size_t>(ib - 1)]).x();
      if (i > 0 && (ahead > 0.0) != (previous > 0.0)) ++sign_changes;
      previous = ahead;
    }
    EXPECT_GE(sign_changes, kMinCrossings) << a << " vs " << b;
  }
}

TEST(StudioScene, TheHorseMovesAndTheTrackingCameraFollowsIt) {
  const StudioScene scene = Build(SmallClip("horse-gallop"));
  const double start = MeanVertex(scene.Frame(0).subject[0]).x();
  const double end = MeanVertex(scene.Frame(80).subject[0]).x();
  EXPECT_GT(end - start, 20.0);
  EXPECT_NEAR(scene.Camera(80).target.x() - scene.Camera(0).target.x(), end - start, 3.0);
}

TEST(StudioScene, TheBirdsWingsBeatUpAndDown) {
  const StudioScene scene = Build(SmallClip("bird-flap", 16));
  const int wing = PartId(scene, "left_wing");
  const int body = PartId(scene, "body");
  double highest = -1e9;
  double lowest = 1e9;
  for (int i = 0; i < scene.FrameCount(); ++i) {
    const PosedFrame frame = scene.Frame(i);
    const double height = MeanVertex(frame.subject[static_cast<std::size_t>(wing - 1)]).z() -
                          MeanVertex(frame.subject[static_cast<std::size_t>(body - 1)]).z();
    highest = std::max(highest, height);
    lowest = std::min(lowest, height);
  }
  EXPECT_GT(highest, 0.1);
  EXPECT_LT(lowest, -0.02);
}

}  // namespace
}  // namespace swan::studio
