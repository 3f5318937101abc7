#include "core/video/studio_mapping.h"

#include <algorithm>
#include <cctype>
#include <optional>

namespace swan::video {
namespace {

using studio::StudioSubject;

std::vector<std::string> Words(std::string_view text) {
  std::vector<std::string> words;
  std::string current;
  for (char c : text) {
    const auto u = static_cast<unsigned char>(c);
    if (std::isalnum(u) || c == '-') {
      current.push_back(static_cast<char>(std::tolower(u)));
    } else if (!current.empty()) {
      words.push_back(current);
      current.clear();
    }
  }
  if (!current.empty()) words.push_back(current);
  return words;
}

// "horses" -> "horse", "ponies" -> "pony", "boxers" -> "boxer".
std::string Singular(const std::string& w) {
  if (w.size() > 4 && w.ends_with("ies")) return w.substr(0, w.size() - 3) + "y";
  if (w.size() > 3 && w.ends_with("s") && !w.ends_with("ss")) return w.substr(0, w.size() - 1);
  return w;
}

bool AnyOf(const std::vector<std::string>& words, std::initializer_list<std::string_view> keys) {
  return std::any_of(words.begin(), words.end(), [&](const std::string& w) {
    return std::any_of(keys.begin(), keys.end(),
                       [&](std::string_view k) { return w.starts_with(k); });
  });
}

std::optional<StudioSubject> FindSubject(const std::vector<std::string>& words) {
  for (const auto& w : words) {
    const std::string s = Singular(w);
    for (const auto& entry : StudioVocabulary()) {
      if (std::find(entry.nouns.begin(), entry.nouns.end(), s) != entry.nouns.end()) {
        return entry.subject;
      }
    }
  }
  return std::nullopt;
}

// Colour words of the prompt, in order, with their modifiers ("light blue and white").
std::string Colours(const std::vector<std::string>& words) {
  const std::vector<std::string> names = studio::StudioColorNames();
  std::string out;
  for (std::size_t i = 0; i < words.size(); ++i) {
    if (std::find(names.begin(), names.end(), words[i]) == names.end()) continue;
    std::string colour = words[i];
    if (i > 0 && (words[i - 1] == "light" || words[i - 1] == "dark" || words[i - 1] == "pale" ||
                  words[i - 1] == "bright")) {
      colour = words[i - 1] + " " + colour;
    }
    out += (out.empty() ? "" : ", ") + colour;
  }
  return out;
}

}  // namespace

const std::vector<StudioVocabularyEntry>& StudioVocabulary() {
  static const std::vector<StudioVocabularyEntry> vocabulary = {
      {StudioSubject::kHumanoid,
       {"person", "man", "woman", "human", "people", "boy", "girl", "child", "kid", "dancer",
        "ballerina", "dancing", "athlete", "fighter", "boxer", "boxing", "karate", "karateka",
        "kickboxer", "martial", "wrestler", "figure", "actor", "gymnast", "performer"}},
      {StudioSubject::kHorse,
       {"horse", "pony", "stallion", "mare", "foal", "colt", "filly", "mustang", "steed",
        "thoroughbred", "donkey", "zebra"}},
      {StudioSubject::kWhale,
       {"whale", "humpback", "orca", "dolphin", "cetacean", "narwhal", "beluga"}},
      {StudioSubject::kBird,
       {"bird", "gull", "seagull", "eagle", "hawk", "falcon", "pigeon", "dove", "crow", "raven",
        "sparrow", "swallow", "albatross", "parrot", "heron", "stork", "owl"}},
  };
  return vocabulary;
}

Expected<studio::StudioParams> StudioParamsFromPrompt(const PromptSpec& prompt,
                                                      studio::StudioParams base) {
  const std::vector<std::string> subject_words = Words(prompt.segmentation_prompt);
  const std::vector<std::string> all_words = Words(prompt.original_prompt);
  std::optional<StudioSubject> subject = FindSubject(subject_words);
  if (!subject) subject = FindSubject(all_words);
  if (!subject) {
    std::string known;
    for (const auto& entry : StudioVocabulary()) {
      known += (known.empty() ? "" : "; ") + std::string(studio::StudioSubjectName(entry.subject)) +
               " (";
      for (std::size_t i = 0; i < std::min<std::size_t>(entry.nouns.size(), 6); ++i) {
        known += (i ? ", " : "") + entry.nouns[i];
      }
      known += ", ...)";
    }
    return MakeError(ErrorCode::kInvalidParams,
                     "project.prompt: the offline studio cannot show \"" + prompt.segmentation_prompt +
                         "\": it knows " + known +
                         ". Name one of these in the prompt, use a generative backend "
                         "(--video.backend=comfyui with a ComfyUI server), or import a video "
                         "(swan run --video FILE)");
  }
  base.subject = *subject;
  if (*subject == StudioSubject::kHumanoid) {
    const bool fighting = AnyOf(all_words, {"box", "fight", "punch", "karate", "kick", "spar",
                                            "martial", "wrestl"});
    base.mocap_file = fighting ? "Boxing_Toes.bvh" : "01_01.bvh";
  }
  std::string colours = Colours(subject_words);
  if (colours.empty()) colours = Colours(all_words);
  if (!colours.empty()) base.colors = colours;
  if (AnyOf(all_words, {"clutter", "busy", "crowded"})) {
    base.background = studio::StudioBackground::kCluttered;
  } else if (AnyOf(all_words, {"plain", "blank", "studio"})) {
    base.background = studio::StudioBackground::kPlain;
  }
  if (auto ok = base.Validate(); !ok) return tl::unexpected<Error>(ok.error());
  return base;
}

}  // namespace swan::video
