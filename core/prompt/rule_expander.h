// The offline prompt expander: fills the five fields of the structured prompt with rules that
// enforce the paper's constraints for segmentable, trackable videos (Methods, "Prompt Expansion"):
// diffuse light; the subject fully visible and prominent; an orthogonal side view facing right;
// a static, uncluttered background; a parallel tracking shot when the subject moves through
// space. The subject noun phrase ("a white horse") becomes the segmentation prompt.
#pragma once

#include <string>
#include <string_view>

#include "core/common/error.h"
#include "core/prompt/prompt_spec.h"

namespace swan {

// The pieces the rules read out of a prompt.
struct PromptAnalysis {
  std::string subject;       // noun phrase without article: "white horse"
  std::string motion;        // the rest, from the first verb: "galloping across a field"
  bool moves_through_space = false;
  bool aquatic = false;      // lives in water (a whale): the scene keeps a calm water line
};

// kInvalidParams for an empty prompt, one without any word, or one longer than 2000 characters.
Expected<PromptAnalysis> AnalysePrompt(std::string_view prompt);

// "a white horse" / "an orange cat": the phrase with an indefinite article.
std::string WithIndefiniteArticle(std::string_view noun_phrase);

Expected<PromptSpec> ExpandPromptWithRules(std::string_view prompt);

}  // namespace swan
