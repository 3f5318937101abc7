// `swan studio list`, `swan studio clip` and `swan run` with the model subject, through the real
// binary. Rendering needs an off-screen GL context (OSMesa on Debian); without one these tests
// skip.
#include <gtest/gtest.h>

#include <filesystem>
#include <nlohmann/json.hpp>
#include <opencv2/core.hpp>
#include <string>

#include "core/common/error.h"
#include "core/studio/studio_ground_truth.h"
#include "core/studio/studio_scene.h"
#include "tests/core/studio/model_fixture.h"
#include "tests/support/cli_runner.h"
#include "tests/support/temp_dir.h"

namespace swan {
namespace {

namespace fs = std::filesystem;
using testing::Swan;

#define SKIP_WITHOUT_GL(result)                                    \
  if ((result).status == ExitStatusFor(ErrorCode::kUnavailable)) { \
    GTEST_SKIP() << "no off-screen GL context: " << (result).err;  \
  }

TEST(StudioCli, ListPrintsEveryNamedClip) {
  testing::TempDir dir;
  const auto r = Swan(dir, "studio list");
  ASSERT_EQ(r.status, 0) << r.err;
  for (const auto& name : studio::StudioClipNames()) {
    EXPECT_NE(r.out.find(name + "\n"), std::string::npos) << name;
  }
  const auto j = Swan(dir, "studio list --json");
  ASSERT_EQ(j.status, 0) << j.err;
  EXPECT_EQ(nlohmann::json::parse(j.out)["clips"].size(), studio::StudioClipNames().size());
}

TEST(StudioCli, ClipRendersANamedClipWithItsGroundTruth) {
  testing::TempDir dir;
  const auto r = Swan(dir, "--json studio clip bird-flap -o clip --size 64x36 --frames 3");
  SKIP_WITHOUT_GL(r);
  ASSERT_EQ(r.status, 0) << r.err;
  const auto j = nlohmann::json::parse(r.out);
  EXPECT_EQ(j["frames"], 3);
  EXPECT_EQ(j["width"], 64);
  auto clip = studio::LoadStudioClip(dir / "clip");
  ASSERT_TRUE(clip) << clip.error().message;
  EXPECT_EQ(clip->video.FrameCount(), 3);
  EXPECT_EQ(clip->video.Width(), 64);
  EXPECT_EQ(clip->truth.surface.size(), 3U);
  EXPECT_GT(cv::countNonZero(clip->truth.masks.Frame(2)), 0);
}

TEST(StudioCli, ClipNamesTheValidClipsForAnUnknownOneAndRefusesAZeroSize) {
  testing::TempDir dir;
  const auto unknown = Swan(dir, "studio clip unicorn -o clip");
  EXPECT_EQ(unknown.status, ExitStatusFor(ErrorCode::kInvalidArgument));
  EXPECT_NE(unknown.err.find("unicorn"), std::string::npos) << unknown.err;
  EXPECT_NE(unknown.err.find("horse-gallop"), std::string::npos) << unknown.err;
  const auto zero = Swan(dir, "studio clip dancer -o clip --size 0x0");
  EXPECT_EQ(zero.status, ExitStatusFor(ErrorCode::kInvalidArgument));
  EXPECT_NE(zero.err.find("zero-size"), std::string::npos) << zero.err;
  EXPECT_FALSE(fs::exists(dir / "clip"));
}

TEST(StudioCli, ClipFilmsAModelFileAndReportsABrokenOne) {
  testing::TempDir dir;
  ASSERT_TRUE(testing::WriteWormGltf(dir / "worm.gltf"));
  const auto r =
      Swan(dir, "--json studio clip model --model worm.gltf -o clip --size 96x54 --frames 4");
  SKIP_WITHOUT_GL(r);
  ASSERT_EQ(r.status, 0) << r.err;
  EXPECT_EQ(nlohmann::json::parse(r.out)["parts"], 2);
  auto clip = studio::LoadStudioClip(dir / "clip");
  ASSERT_TRUE(clip) << clip.error().message;
  EXPECT_EQ(clip->truth.parts.size(), 2U);
  EXPECT_EQ(clip->truth.parts[1].name, "tip_bone");

  ASSERT_TRUE(WriteFileAtomic(dir / "broken.gltf", std::string_view("{\"asset\": ")));
  const auto broken = Swan(dir, "studio clip model --model broken.gltf -o other");
  EXPECT_EQ(broken.status, ExitStatusFor(ErrorCode::kCorruptData)) << broken.err;
  EXPECT_NE(broken.err.find("broken.gltf"), std::string::npos) << broken.err;
  EXPECT_NE(broken.err.find("assimp says"), std::string::npos) << broken.err;
  const auto missing = Swan(dir, "studio clip model -o other");
  EXPECT_EQ(missing.status, ExitStatusFor(ErrorCode::kInvalidArgument));
  EXPECT_NE(missing.err.find("--model"), std::string::npos) << missing.err;
}

TEST(StudioCli, RunFilmsAModelFileRelativeToTheProjectFolder) {
  testing::TempDir dir;
  ASSERT_TRUE(testing::WriteWormGltf(dir / "p/worm.gltf"));
  const std::string args =
      "--json run -p p --to video --video.subject=model --video.model-file=worm.gltf "
      "--video.frames=4 --video.width-px=96 --video.height-px=54";
  const auto r = Swan(dir, args);
  SKIP_WITHOUT_GL(r);
  ASSERT_EQ(r.status, 0) << r.err;
  const auto j = nlohmann::json::parse(r.out);
  const nlohmann::json* video = nullptr;
  for (const auto& stage : j["stages"]) {
    if (stage["stage"] == "video") video = &stage;
  }
  ASSERT_NE(video, nullptr) << r.out;
  EXPECT_EQ((*video)["backend"], "studio");
  EXPECT_EQ((*video)["status"], "computed");
  const fs::path out = dir / (*video)["dir"].get<std::string>();
  auto truth = studio::LoadStudioGroundTruth(out / "ground_truth");
  ASSERT_TRUE(truth) << truth.error().message;
  EXPECT_EQ(truth->parts.size(), 2U);
  EXPECT_EQ(truth->FrameCount(), 4);

  // The same run again comes from the cache; a changed model file renders again.
  const auto cached = Swan(dir, args);
  ASSERT_EQ(cached.status, 0) << cached.err;
  for (const auto& stage : nlohmann::json::parse(cached.out)["stages"]) {
    if (stage["stage"] == "video") {
      EXPECT_EQ(stage["status"], "cached") << cached.out;
    }
  }
  testing::WormOptions plain;
  plain.uv = false;
  ASSERT_TRUE(testing::WriteWormGltf(dir / "p/worm.gltf", plain));
  const auto changed = Swan(dir, args);
  ASSERT_EQ(changed.status, 0) << changed.err;
  const auto k = nlohmann::json::parse(changed.out);
  for (const auto& stage : k["stages"]) {
    if (stage["stage"] == "video") {
      EXPECT_EQ(stage["status"], "computed") << changed.out;
    }
  }

  const auto missing = Swan(dir,
                            "run -p p --to video --video.subject=model "
                            "--video.model-file=gone.fbx --video.frames=2");
  EXPECT_EQ(missing.status, ExitStatusFor(ErrorCode::kNotFound)) << missing.err;
  EXPECT_NE(missing.err.find("gone.fbx"), std::string::npos) << missing.err;
}

}  // namespace
}  // namespace swan
