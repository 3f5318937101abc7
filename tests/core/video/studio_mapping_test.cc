#include "core/video/studio_mapping.h"

#include <gtest/gtest.h>

#include "core/prompt/rule_expander.h"

namespace swan::video {
namespace {

using studio::StudioSubject;

Expected<studio::StudioParams> Map(const std::string& prompt) {
  auto spec = ExpandPromptWithRules(prompt);
  EXPECT_TRUE(spec) << prompt;
  return StudioParamsFromPrompt(*spec, studio::StudioParams{});
}

TEST(StudioParamsFromPrompt, MapsSynonymsToTheStudioSubjects) {
  const std::vector<std::pair<std::string, StudioSubject>> cases = {
      {"a pony trotting across a meadow", StudioSubject::kHorse},
      {"A black stallion galloping", StudioSubject::kHorse},
      {"a ballerina spinning", StudioSubject::kHumanoid},
      {"A karate fighter kicking", StudioSubject::kHumanoid},
      {"a humpback breaching", StudioSubject::kWhale},
      {"an orca leaping out of the sea", StudioSubject::kWhale},
      {"a seagull flying over the beach", StudioSubject::kBird},
  };
  for (const auto& [prompt, subject] : cases) {
    auto params = Map(prompt);
    ASSERT_TRUE(params) << prompt << ": " << params.error().message;
    EXPECT_EQ(params->subject, subject) << prompt;
  }
}

TEST(StudioParamsFromPrompt, PicksTheMotionCaptureFromTheMotion) {
  auto boxer = Map("a boxer throwing punches");
  ASSERT_TRUE(boxer);
  EXPECT_EQ(boxer->mocap_file, "Boxing_Toes.bvh");
  auto dancer = Map("a dancer performing a pirouette");
  ASSERT_TRUE(dancer);
  EXPECT_EQ(dancer->mocap_file, "01_01.bvh");
}

TEST(StudioParamsFromPrompt, TakesColourAdjectivesFromTheSubject) {
  auto horse = Map("a white horse galloping across a field");
  ASSERT_TRUE(horse) << horse.error().message;
  EXPECT_EQ(horse->colors, "white");
  auto dancer = Map("a dancer in a dark blue and white dress spinning");
  ASSERT_TRUE(dancer) << dancer.error().message;
  EXPECT_EQ(dancer->colors, "dark blue, white");
}

TEST(StudioParamsFromPrompt, AnUnknownSubjectListsTheSubjectsAndTheAlternatives) {
  auto rex = Map("A T-Rex roaring on a rock");
  ASSERT_FALSE(rex);
  EXPECT_EQ(rex.error().code, ErrorCode::kInvalidParams);
  for (const char* part : {"humanoid", "horse", "whale", "bird", "--video.backend=comfyui",
                           "--video FILE", "T-Rex"}) {
    EXPECT_NE(rex.error().message.find(part), std::string::npos) << part << ": "
                                                                 << rex.error().message;
  }
}

}  // namespace
}  // namespace swan::video
