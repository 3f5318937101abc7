#include "core/segment/segment_stage.h"

#include <gtest/gtest.h>

#include <cstdlib>

#include "core/model/mask_sequence.h"
#include "core/model/video.h"
#include "core/prompt/prompt_spec.h"
#include "core/segment/isnet.h"
#include "tests/core/segment/synthetic_clip.h"
#include "tests/support/temp_dir.h"

namespace swan::segment {
namespace {

struct StageFixture {
  swan::testing::TempDir dir;
  pipeline::StageContext ctx;

  explicit StageFixture(bool with_truth) {
    const auto clip = testing::MakeSyntheticClip(160, 90, 4, 0);
    PromptSpec spec;
    spec.original_prompt = "a red ball";
    spec.cinematic_enhancement = "soft light";
    spec.camera_angle_and_shot_type = "full shot";
    spec.scene_description = "a ball";
    spec.motion_description = "it rolls";
    spec.segmentation_prompt = "a red ball";
    EXPECT_TRUE(SavePromptSpec(spec, dir / "prompt"));
    EXPECT_TRUE(SaveVideo(clip.video, dir / "video"));
    if (with_truth) {
      EXPECT_TRUE(SaveMaskSequence(clip.truth, dir / "video" / "ground_truth"));
    }
    std::filesystem::create_directories(dir / "out");
    ctx.inputs = {{"prompt", dir / "prompt", "p"}, {"video", dir / "video", "v"}};
    ctx.params = SegmentParamTable().Schema().Defaults();
    ctx.output_dir = dir / "out";
    ctx.project_dir = dir.Path();
  }
};

const pipeline::StageBackend& Backend(const pipeline::StageDefinition& stage,
                                      const std::string& name) {
  const auto* backend = stage.FindBackend(name);
  EXPECT_NE(backend, nullptr) << name;
  return *backend;
}

TEST(SegmentStageTest, DeclaresClassicalAsDefaultWithIsnetAndTruthBackends) {
  const auto stage = SegmentStageDefinition();
  EXPECT_EQ(stage.default_backend, "classical");
  EXPECT_NE(stage.FindBackend("isnet"), nullptr);
  EXPECT_NE(stage.FindBackend("truth"), nullptr);
  EXPECT_NE(stage.params.Find("isnet_stride"), nullptr);
  EXPECT_NE(stage.params.Find("work_width_px"), nullptr);
}

TEST(SegmentStageTest, ClassicalBackendWritesPngMasksTheDescriptionCounts) {
  StageFixture f(false);
  const auto stage = SegmentStageDefinition();
  auto outcome = Backend(stage, "classical").run(f.ctx);
  ASSERT_TRUE(outcome) << outcome.error().message;
  EXPECT_TRUE(std::filesystem::exists(f.dir / "out" / "masks" / "000000.png"));
  auto described = stage.describe(f.dir / "out");
  ASSERT_TRUE(described) << described.error().message;
  EXPECT_EQ((*described)["frames"], 4);
  EXPECT_EQ((*described)["empty_frames"], 0);
}

TEST(SegmentStageTest, TruthBackendCopiesTheStudioGroundTruth) {
  StageFixture f(true);
  auto outcome = Backend(SegmentStageDefinition(), "truth").run(f.ctx);
  ASSERT_TRUE(outcome) << outcome.error().message;
  auto copied = LoadMaskSequence(f.dir / "out");
  auto truth = LoadMaskSequence(f.dir / "video" / "ground_truth");
  ASSERT_TRUE(copied && truth);
  ASSERT_EQ(copied->FrameCount(), truth->FrameCount());
  for (int t = 0; t < truth->FrameCount(); ++t) EXPECT_EQ(copied->Area(t), truth->Area(t));
}

TEST(SegmentStageTest, TruthBackendWithoutGroundTruthSaysWhichBackendsToUse) {
  StageFixture f(false);
  auto outcome = Backend(SegmentStageDefinition(), "truth").run(f.ctx);
  ASSERT_FALSE(outcome);
  EXPECT_EQ(outcome.error().code, ErrorCode::kNotFound);
  EXPECT_NE(outcome.error().message.find("ground truth"), std::string::npos);
  EXPECT_NE(outcome.error().message.find("classical"), std::string::npos);
}

TEST(IsnetTest, AMissingModelFileSaysHowToGetTheWeights) {
  auto found = FindIsnetModel("/nonexistent/isnet_fp32.onnx");
  ASSERT_FALSE(found);
  EXPECT_EQ(found.error().code, ErrorCode::kNotFound);
  EXPECT_NE(found.error().message.find("get-isnet-weights.sh"), std::string::npos);
  EXPECT_NE(found.error().message.find("/nonexistent/isnet_fp32.onnx"), std::string::npos);
}

TEST(IsnetTest, TheModelDirectoryVariableIsSearchedFirst) {
  ::setenv("SWAN_MODEL_DIR", "/opt/models", 1);
  const auto candidates = IsnetModelCandidates("");
  ::unsetenv("SWAN_MODEL_DIR");
  ASSERT_FALSE(candidates.empty());
  EXPECT_EQ(candidates.front(), std::filesystem::path("/opt/models/isnet_fp32.onnx"));
}

}  // namespace
}  // namespace swan::segment
