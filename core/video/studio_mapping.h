// The embedded "text-to-video": maps a structured prompt onto a studio scene (subject, motion
// capture, colours, background) using a small vocabulary with synonyms.
#pragma once

#include <string>
#include <vector>

#include "core/common/error.h"
#include "core/prompt/prompt_spec.h"
#include "core/studio/studio_scene.h"

namespace swan::video {

struct StudioVocabularyEntry {
  studio::StudioSubject subject;
  std::vector<std::string> nouns;  // singular nouns that name the subject
};

// The subjects the studio can show and the words that name them.
const std::vector<StudioVocabularyEntry>& StudioVocabulary();

// `base` with subject, mocap file, colours and background taken from the prompt. The subject is
// looked for in the segmentation prompt first, then in the original prompt. kInvalidParams for
// a subject the studio cannot show, listing the available subjects and how to use a generative
// backend or import a video instead.
Expected<studio::StudioParams> StudioParamsFromPrompt(const PromptSpec& prompt,
                                                      studio::StudioParams base);

}  // namespace swan::video
