#include "core/prompt/prompt_spec.h"

#include <gtest/gtest.h>

#include <nlohmann/json.hpp>

#include "core/common/atomic_file.h"
#include "tests/support/temp_dir.h"

namespace swan {
namespace {

PromptSpec Example() {
  PromptSpec s;
  s.original_prompt = "a cat on a wall";
  s.cinematic_enhancement = "Overcast daytime, soft light.";
  s.camera_angle_and_shot_type = "Full shot, side view";
  s.scene_description = "An orange cat standing on a wall.";
  s.motion_description = "The cat walks to the right";
  s.segmentation_prompt = "an orange cat";
  return s;
}

TEST(PromptSpec, AssemblesImageAndVideoPromptsWithoutDoubledFullStops) {
  const PromptSpec s = Example();
  EXPECT_EQ(s.ImagePrompt(),
            "Overcast daytime, soft light. Full shot, side view. An orange cat standing on a wall.");
  EXPECT_EQ(s.VideoPrompt(), s.ImagePrompt() + " The cat walks to the right.");
}

TEST(PromptSpec, RoundTripsThroughItsArtifact) {
  swan::testing::TempDir dir;
  ASSERT_TRUE(SavePromptSpec(Example(), dir.Path()));
  auto back = LoadPromptSpec(dir.Path());
  ASSERT_TRUE(back) << back.error().message;
  EXPECT_EQ(ToJson(*back), ToJson(Example()));
}

TEST(PromptSpec, ACorruptArtifactIsRejectedNamingTheFile) {
  swan::testing::TempDir dir;
  ASSERT_TRUE(WriteFileAtomic(dir / "prompt.json", std::string_view(R"({"format": "swan-prompt"})")));
  auto back = LoadPromptSpec(dir.Path());
  ASSERT_FALSE(back);
  EXPECT_EQ(back.error().code, ErrorCode::kCorruptData);
  EXPECT_NE(back.error().message.find("prompt.json"), std::string::npos);
}

TEST(PromptSpecFromLlmJson, AcceptsExactlyTheFiveKeys) {
  nlohmann::json j;
  for (const char* key : kPromptJsonKeys) j[key] = std::string("value of ") + key;
  auto spec = PromptSpecFromLlmJson(j, "p");
  ASSERT_TRUE(spec) << spec.error().message;
  EXPECT_EQ(spec->segmentation_prompt, "value of Segmentation Prompt");

  nlohmann::json extra = j;
  extra["Mood"] = "calm";
  auto e = PromptSpecFromLlmJson(extra, "p");
  ASSERT_FALSE(e);
  EXPECT_NE(e.error().message.find("\"Mood\""), std::string::npos);

  nlohmann::json missing = j;
  missing.erase("Scene Description");
  auto m = PromptSpecFromLlmJson(missing, "p");
  ASSERT_FALSE(m);
  EXPECT_NE(m.error().message.find("lacks the key \"Scene Description\""), std::string::npos);

  nlohmann::json nested = j;
  nested["Motion Description"] = nlohmann::json::object();
  EXPECT_FALSE(PromptSpecFromLlmJson(nested, "p"));
}

}  // namespace
}  // namespace swan
