#include "core/prompt/rule_expander.h"

#include <algorithm>
#include <array>
#include <cctype>
#include <vector>

namespace swan {
namespace {

constexpr std::size_t kMaxPromptChars = 2000;
// A subject phrase longer than this is cut: segmentation prompts are short noun phrases.
constexpr std::size_t kMaxSubjectWords = 5;

constexpr std::array<std::string_view, 9> kDeterminers = {"a",    "an",  "the",  "one", "some",
                                                          "this", "that", "my", "our"};
constexpr std::array<std::string_view, 26> kPrepositions = {
    "in",    "on",      "at",     "across", "through", "over",    "under",   "with",  "from",
    "out",   "into",    "near",   "by",     "along",   "against", "around",  "above", "below",
    "onto",  "towards", "toward", "past",   "beside",  "between", "behind", "while"};
constexpr std::array<std::string_view, 16> kVerbs = {
    "is",   "are",  "runs",  "walks", "jumps", "flies", "swims", "dances",
    "does", "spins", "turns", "leaps", "moves", "rolls", "gallops", "breaches"};
// Motion words that mean the subject travels, so the camera must track it.
constexpr std::array<std::string_view, 22> kTravelWords = {
    "gallop", "run",   "walk",   "trot",  "fly",    "flies",  "flying", "swim",
    "glide",  "across", "through", "along", "sprint", "race",   "racing", "chase",
    "crawl",  "march", "stride", "soar",   "travel", "towards"};
constexpr std::array<std::string_view, 12> kAquatic = {"whale", "dolphin", "orca", "shark",
                                                       "fish",  "seal",    "turtle", "octopus",
                                                       "squid", "manta",   "ray", "otter"};

std::string Lower(std::string_view s) {
  std::string out(s);
  std::transform(out.begin(), out.end(), out.begin(),
                 [](unsigned char c) { return static_cast<char>(std::tolower(c)); });
  return out;
}

template <std::size_t N>
bool Contains(const std::array<std::string_view, N>& words, std::string_view w) {
  return std::find(words.begin(), words.end(), w) != words.end();
}

// Words of the prompt, punctuation other than '-' and '\'' split off as its own token.
std::vector<std::string> Tokens(std::string_view text) {
  std::vector<std::string> tokens;
  std::string current;
  auto flush = [&] {
    if (!current.empty()) tokens.push_back(current), current.clear();
  };
  for (char c : text) {
    const auto u = static_cast<unsigned char>(c);
    if (std::isalnum(u) || c == '-' || c == '\'' || u >= 0x80) {
      current.push_back(c);
    } else {
      flush();
      if (!std::isspace(u)) tokens.emplace_back(1, c);
    }
  }
  flush();
  return tokens;
}

bool IsPunctuation(const std::string& t) {
  return t.size() == 1 && !std::isalnum(static_cast<unsigned char>(t[0]));
}

bool IsVerbLike(const std::string& lower) {
  return (lower.size() > 4 && lower.ends_with("ing")) || Contains(kVerbs, lower);
}

std::string Join(const std::vector<std::string>& words, std::size_t begin, std::size_t end) {
  std::string out;
  for (std::size_t i = begin; i < end; ++i) {
    const bool glue = IsPunctuation(words[i]) && words[i] != "(";
    if (!out.empty() && !glue) out += ' ';
    out += words[i];
  }
  return out;
}

std::string Capitalised(std::string s) {
  if (!s.empty()) s[0] = static_cast<char>(std::toupper(static_cast<unsigned char>(s[0])));
  return s;
}

}  // namespace

std::string WithIndefiniteArticle(std::string_view noun_phrase) {
  const std::string lower = Lower(noun_phrase);
  // "an" before a vowel sound; "a" before "uni-"/"eu-"/"one" (a unicorn), "an" before "hour".
  bool vowel = !lower.empty() && std::string_view("aeiou").find(lower[0]) != std::string_view::npos;
  if (lower.starts_with("uni") || lower.starts_with("eu") || lower.starts_with("one")) vowel = false;
  if (lower.starts_with("hour") || lower.starts_with("honest")) vowel = true;
  return std::string(vowel ? "an " : "a ") + std::string(noun_phrase);
}

Expected<PromptAnalysis> AnalysePrompt(std::string_view prompt) {
  if (prompt.size() > kMaxPromptChars) {
    return MakeError(ErrorCode::kInvalidParams,
                     "project.prompt is " + std::to_string(prompt.size()) +
                         " characters long; shorten it to at most 2000 (one or two sentences "
                         "describing the subject and its motion)");
  }
  const std::vector<std::string> tokens = Tokens(prompt);
  std::size_t i = 0;
  while (i < tokens.size() && (IsPunctuation(tokens[i]) || Contains(kDeterminers, Lower(tokens[i])))) {
    ++i;
  }
  const std::size_t subject_begin = i;
  while (i < tokens.size()) {
    const std::string lower = Lower(tokens[i]);
    if (IsPunctuation(tokens[i]) || Contains(kPrepositions, lower) || IsVerbLike(lower) ||
        lower == "and" || lower == "who" || lower == "that" || lower == "which") {
      break;
    }
    ++i;
  }
  if (i == subject_begin) {
    return MakeError(ErrorCode::kInvalidParams,
                     "project.prompt \"" + std::string(prompt) +
                         "\" names no subject; start it with what the show depicts, e.g. \"A "
                         "white horse galloping across a field\"");
  }
  PromptAnalysis analysis;
  const std::size_t subject_end = std::min(i, subject_begin + kMaxSubjectWords);
  // Keep the last words: the head noun ends the phrase ("large grey humpback whale").
  analysis.subject = Join(tokens, subject_end - std::min(subject_end - subject_begin, kMaxSubjectWords),
                          subject_end);
  std::size_t motion_begin = i;
  while (motion_begin < tokens.size() &&
         (IsPunctuation(tokens[motion_begin]) || Lower(tokens[motion_begin]) == "who" ||
          Lower(tokens[motion_begin]) == "is" || Lower(tokens[motion_begin]) == "are")) {
    ++motion_begin;
  }
  std::size_t motion_end = tokens.size();
  while (motion_end > motion_begin && IsPunctuation(tokens[motion_end - 1])) --motion_end;
  analysis.motion = Join(tokens, motion_begin, motion_end);
  for (std::size_t t = motion_begin; t < motion_end; ++t) {
    const std::string lower = Lower(tokens[t]);
    for (std::string_view travel : kTravelWords) {
      analysis.moves_through_space = analysis.moves_through_space || lower.starts_with(travel);
    }
  }
  for (std::size_t t = subject_begin; t < subject_end; ++t) {
    std::string lower = Lower(tokens[t]);
    if (lower.ends_with("s") && lower.size() > 3) lower.pop_back();
    analysis.aquatic = analysis.aquatic || Contains(kAquatic, lower);
  }
  return analysis;
}

Expected<PromptSpec> ExpandPromptWithRules(std::string_view prompt) {
  auto analysis = AnalysePrompt(prompt);
  if (!analysis) return tl::unexpected<Error>(analysis.error());
  const std::string subject = WithIndefiniteArticle(analysis->subject);
  const std::string the_subject = "the " + analysis->subject;

  PromptSpec spec;
  spec.original_prompt = std::string(prompt);
  spec.cinematic_enhancement =
      "Daytime under an overcast sky, soft diffused light, flat even illumination with no strong "
      "shadows, highlights or reflections";
  spec.camera_angle_and_shot_type =
      analysis->moves_through_space
          ? "Full shot, parallel tracking shot that follows the subject from the side at its "
            "speed, orthogonal side view (profile) with the subject facing right, the whole "
            "subject 100% visible and prominently sized in the centre of the frame"
          : "Full shot, static camera, orthogonal side view (profile) with the subject facing "
            "right, the whole subject 100% visible and prominently sized in the centre of the "
            "frame";
  const std::string background =
      analysis->aquatic
          ? "just below a calm, flat, mirror-like sea surface that meets a plain pale sky; no "
            "spray, waves or other animals"
          : "in front of a plain, static, uncluttered, evenly lit background with no grass, dust, "
            "water or objects that could hide any part of it";
  spec.scene_description = Capitalised(subject) + " in its starting pose, seen from the side and "
                           "facing right, " + background;
  spec.motion_description =
      analysis->motion.empty()
          ? Capitalised(the_subject) + " moves naturally in place, one clear movement after "
                                       "another, staying fully in frame"
          : Capitalised(the_subject) + (Lower(analysis->motion).find(' ') != std::string::npos &&
                                                  Lower(analysis->motion).substr(
                                                      0, Lower(analysis->motion).find(' '))
                                                      .ends_with("ing")
                                              ? " is "
                                              : " ") +
                analysis->motion + ", one clear movement after another, staying fully in frame";
  spec.segmentation_prompt = subject;
  if (auto ok = spec.Validate(); !ok) return tl::unexpected<Error>(ok.error());
  return spec;
}

}  // namespace swan
