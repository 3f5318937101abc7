#include "core/prompt/prompt_spec.h"

#include <nlohmann/json.hpp>

#include "core/common/atomic_file.h"

namespace swan {
namespace {

constexpr const char* kFileName = "prompt.json";

std::string CollapseStops(std::string text) {
  std::string out;
  out.reserve(text.size());
  for (char c : text) {
    if (c == '.' && !out.empty() && out.back() == '.') continue;
    out.push_back(c);
  }
  return out;
}

std::string Trimmed(const std::string& s) {
  const auto begin = s.find_first_not_of(" \t\n\r");
  if (begin == std::string::npos) return {};
  const auto end = s.find_last_not_of(" \t\n\r");
  return s.substr(begin, end - begin + 1);
}

struct FieldRef {
  const char* snake;
  std::string PromptSpec::*member;
};

constexpr FieldRef kFields[] = {
    {"cinematic_enhancement", &PromptSpec::cinematic_enhancement},
    {"camera_angle_and_shot_type", &PromptSpec::camera_angle_and_shot_type},
    {"scene_description", &PromptSpec::scene_description},
    {"motion_description", &PromptSpec::motion_description},
    {"segmentation_prompt", &PromptSpec::segmentation_prompt},
};

}  // namespace

std::string PromptSpec::ImagePrompt() const {
  return CollapseStops(Trimmed(cinematic_enhancement) + ". " + Trimmed(camera_angle_and_shot_type) +
                       ". " + Trimmed(scene_description) + ".");
}

std::string PromptSpec::VideoPrompt() const {
  return CollapseStops(ImagePrompt() + " " + Trimmed(motion_description) + ".");
}

Expected<void> PromptSpec::Validate() const {
  for (const auto& f : kFields) {
    if (Trimmed(this->*f.member).empty()) {
      return MakeError(ErrorCode::kInvalidArgument,
                       std::string("the structured prompt's field '") + f.snake + "' is empty");
    }
  }
  return {};
}

Expected<PromptSpec> PromptSpecFromLlmJson(const nlohmann::json& object,
                                           const std::string& original_prompt) {
  auto fail = [](std::string message) -> Expected<PromptSpec> {
    return MakeError(ErrorCode::kCorruptData, std::move(message));
  };
  if (!object.is_object()) return fail("the answer must be one flat JSON object");
  for (const auto& [key, value] : object.items()) {
    bool known = false;
    for (const char* k : kPromptJsonKeys) known = known || key == k;
    if (!known) return fail("the answer has an unexpected key \"" + key + "\"");
  }
  PromptSpec spec;
  spec.original_prompt = original_prompt;
  for (std::size_t i = 0; i < std::size(kPromptJsonKeys); ++i) {
    const char* key = kPromptJsonKeys[i];
    if (!object.contains(key)) return fail(std::string("the answer lacks the key \"") + key + "\"");
    const auto& value = object[key];
    if (!value.is_string()) return fail(std::string("the value of \"") + key + "\" must be a string");
    const std::string text = Trimmed(value.get<std::string>());
    if (text.empty()) return fail(std::string("the value of \"") + key + "\" is empty");
    spec.*kFields[i].member = text;
  }
  return spec;
}

nlohmann::json ToJson(const PromptSpec& spec) {
  nlohmann::json j = {{"format", "swan-prompt"}, {"version", 1},
                      {"original_prompt", spec.original_prompt}};
  for (const auto& f : kFields) j[f.snake] = spec.*f.member;
  j["image_prompt"] = spec.ImagePrompt();
  j["video_prompt"] = spec.VideoPrompt();
  return j;
}

Expected<PromptSpec> PromptSpecFromJson(const nlohmann::json& j, const std::string& source) {
  auto corrupt = [&](const std::string& why) -> Expected<PromptSpec> {
    return MakeError(ErrorCode::kCorruptData, "'" + source + "' " + why);
  };
  if (!j.is_object() || j.value("format", "") != "swan-prompt") {
    return corrupt("is not a SWAN prompt file");
  }
  PromptSpec spec;
  if (!j.contains("original_prompt") || !j["original_prompt"].is_string()) {
    return corrupt("lacks the string field 'original_prompt'");
  }
  spec.original_prompt = j["original_prompt"].get<std::string>();
  for (const auto& f : kFields) {
    if (!j.contains(f.snake) || !j[f.snake].is_string()) {
      return corrupt(std::string("lacks the string field '") + f.snake + "'");
    }
    spec.*f.member = j[f.snake].get<std::string>();
  }
  if (auto ok = spec.Validate(); !ok) return corrupt(ok.error().message);
  return spec;
}

Expected<void> SavePromptSpec(const PromptSpec& spec, const std::filesystem::path& dir) {
  if (auto ok = spec.Validate(); !ok) return ok;
  return WriteFileAtomic(dir / kFileName, ToJson(spec).dump(2) + "\n");
}

Expected<PromptSpec> LoadPromptSpec(const std::filesystem::path& dir) {
  const auto path = dir / kFileName;
  auto text = ReadFileToString(path);
  if (!text) return tl::unexpected<Error>(text.error());
  const auto j = nlohmann::json::parse(*text, nullptr, false);
  if (j.is_discarded()) {
    return MakeError(ErrorCode::kCorruptData, "'" + path.string() + "' is not valid JSON");
  }
  return PromptSpecFromJson(j, path.string());
}

}  // namespace swan
