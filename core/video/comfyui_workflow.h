// ComfyUI API-format workflows shipped in resources/comfyui/, and the table that maps their
// logical inputs (prompts, seed, size, length, fps, start image, filename prefix) to node inputs
// (resources/comfyui/workflows.json).
#pragma once

#include <filesystem>
#include <map>
#include <nlohmann/json.hpp>
#include <string>
#include <utility>
#include <vector>

#include "core/common/error.h"

namespace swan::video {

struct ComfyWorkflow {
  std::string name;
  std::string output;      // "image" or "video": what the workflow produces
  nlohmann::json graph;    // API format: {"<node id>": {"class_type": ..., "inputs": {...}}}
  // logical input -> every (node id, input name) it sets
  std::map<std::string, std::vector<std::pair<std::string, std::string>>> inputs;

  // Sets logical input `input` on every node input it maps to. kInvalidArgument naming the
  // workflow and the input when the workflow has no such logical input.
  Expected<void> Set(const std::string& input, const nlohmann::json& value);
  [[nodiscard]] bool Has(const std::string& input) const { return inputs.count(input) > 0; }
};

// Loads the named workflow from the table in `table_path`. kNotFound listing the known names;
// kCorruptData when the table or the graph is malformed or maps to a node or input that the
// graph does not have.
Expected<ComfyWorkflow> LoadComfyWorkflow(const std::filesystem::path& table_path,
                                          const std::string& name);

// The same from the shipped resources (core/common/resources.h).
Expected<ComfyWorkflow> LoadShippedComfyWorkflow(const std::string& name);

}  // namespace swan::video
