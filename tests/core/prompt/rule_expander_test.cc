#include "core/prompt/rule_expander.h"

#include <gtest/gtest.h>

namespace swan {
namespace {

bool Has(const std::string& text, std::string_view part) {
  return text.find(part) != std::string::npos;
}

TEST(AnalysePrompt, ExtractsTheSubjectNounPhraseAndTheMotion) {
  auto a = AnalysePrompt("A white horse galloping across a field");
  ASSERT_TRUE(a);
  EXPECT_EQ(a->subject, "white horse");
  EXPECT_EQ(a->motion, "galloping across a field");
  EXPECT_TRUE(a->moves_through_space);

  auto b = AnalysePrompt("The ballerina spins on one leg.");
  ASSERT_TRUE(b);
  EXPECT_EQ(b->subject, "ballerina");
  EXPECT_FALSE(b->moves_through_space);

  auto c = AnalysePrompt("a humpback whale breaching out of calm water");
  ASSERT_TRUE(c);
  EXPECT_EQ(c->subject, "humpback whale");
  EXPECT_TRUE(c->aquatic);

  auto d = AnalysePrompt("T-Rex");
  ASSERT_TRUE(d);
  EXPECT_EQ(d->subject, "T-Rex");
  EXPECT_TRUE(d->motion.empty());
}

TEST(WithIndefiniteArticle, ChoosesAOrAnByTheSound) {
  EXPECT_EQ(WithIndefiniteArticle("orange cat"), "an orange cat");
  EXPECT_EQ(WithIndefiniteArticle("horse"), "a horse");
  EXPECT_EQ(WithIndefiniteArticle("unicorn"), "a unicorn");
  EXPECT_EQ(WithIndefiniteArticle("eagle"), "an eagle");
}

TEST(ExpandPromptWithRules, EnforcesThePapersConstraints) {
  auto spec = ExpandPromptWithRules("a white horse galloping across a field");
  ASSERT_TRUE(spec) << spec.error().message;
  EXPECT_EQ(spec->segmentation_prompt, "a white horse");
  EXPECT_TRUE(Has(spec->cinematic_enhancement, "diffused"));
  EXPECT_TRUE(Has(spec->camera_angle_and_shot_type, "tracking shot"));
  EXPECT_TRUE(Has(spec->camera_angle_and_shot_type, "side view"));
  EXPECT_TRUE(Has(spec->camera_angle_and_shot_type, "100% visible"));
  EXPECT_TRUE(Has(spec->scene_description, "facing right"));
  EXPECT_TRUE(Has(spec->scene_description, "uncluttered"));
  EXPECT_TRUE(Has(spec->motion_description, "The white horse is galloping across a field"));
  EXPECT_TRUE(Has(spec->VideoPrompt(), spec->motion_description));
}

TEST(ExpandPromptWithRules, AStationarySubjectGetsAStaticCamera) {
  auto spec = ExpandPromptWithRules("A boxer throwing punches");
  ASSERT_TRUE(spec);
  EXPECT_FALSE(Has(spec->camera_angle_and_shot_type, "tracking"));
  EXPECT_TRUE(Has(spec->camera_angle_and_shot_type, "static camera"));
}

TEST(ExpandPromptWithRules, AVerbInThePresentTenseKeepsItsGrammar) {
  auto spec = ExpandPromptWithRules("A whale breaches and falls back");
  ASSERT_TRUE(spec);
  EXPECT_TRUE(Has(spec->motion_description, "The whale breaches and falls back")) << spec->motion_description;
}

TEST(ExpandPromptWithRules, AnEmptyOrSubjectlessPromptIsAClearError) {
  for (const char* bad : {"", "   ", "...", "galloping across a field"}) {
    auto spec = ExpandPromptWithRules(bad);
    ASSERT_FALSE(spec) << bad;
    EXPECT_EQ(spec.error().code, ErrorCode::kInvalidParams);
    EXPECT_TRUE(Has(spec.error().message, "project.prompt")) << spec.error().message;
  }
  EXPECT_FALSE(ExpandPromptWithRules(std::string(3000, 'a')));
}

}  // namespace
}  // namespace swan
