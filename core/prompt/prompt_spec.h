// The structured prompt of the paper's "Prompt Expansion": five fields that describe lighting,
// camera, the starting scene, the motion and the subject to segment, plus the two text prompts
// derived from them for video generation.
#pragma once

#include <filesystem>
#include <nlohmann/json_fwd.hpp>
#include <string>

#include "core/common/error.h"

namespace swan {

struct PromptSpec {
  std::string original_prompt;
  std::string cinematic_enhancement;       // time of day and lighting (soft, diffused)
  std::string camera_angle_and_shot_type;  // full shot, side view, tracking if moving
  std::string scene_description;           // the starting pose only, background
  std::string motion_description;          // the motion, step by step
  std::string segmentation_prompt;         // short noun phrase with an article: "a white horse"

  // CE. CA. SD. with doubled full stops collapsed (the reference implementation's rule).
  [[nodiscard]] std::string ImagePrompt() const;
  // ImagePrompt() + " " + MD, again with doubled full stops collapsed.
  [[nodiscard]] std::string VideoPrompt() const;

  // kInvalidArgument naming the first empty field.
  [[nodiscard]] Expected<void> Validate() const;
};

// The five keys of the JSON object the LLM must return, in order (the reference's schema).
inline constexpr const char* kPromptJsonKeys[5] = {
    "Cinematic Enhancement", "Camera Angle and Shot Type", "Scene Description",
    "Motion Description", "Segmentation Prompt"};

// Reads an LLM answer object with exactly the five keys of kPromptJsonKeys, each a non-empty
// string. The error message says precisely what is wrong, so it can be fed back to the model.
Expected<PromptSpec> PromptSpecFromLlmJson(const nlohmann::json& object,
                                           const std::string& original_prompt);

// The artifact: prompt.json with snake_case fields and the derived prompts.
nlohmann::json ToJson(const PromptSpec& spec);
Expected<PromptSpec> PromptSpecFromJson(const nlohmann::json& j, const std::string& source);
Expected<void> SavePromptSpec(const PromptSpec& spec, const std::filesystem::path& dir);
// kNotFound if missing, kCorruptData naming the file if malformed.
Expected<PromptSpec> LoadPromptSpec(const std::filesystem::path& dir);

}  // namespace swan
