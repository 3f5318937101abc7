#include "core/video/comfyui_workflow.h"

#include "core/common/atomic_file.h"
#include "core/common/resources.h"

namespace swan::video {
namespace fs = std::filesystem;

Expected<void> ComfyWorkflow::Set(const std::string& input, const nlohmann::json& value) {
  const auto it = inputs.find(input);
  if (it == inputs.end()) {
    return MakeError(ErrorCode::kInvalidArgument,
                     "ComfyUI workflow '" + name + "' has no logical input '" + input + "'");
  }
  for (const auto& [node, key] : it->second) graph[node]["inputs"][key] = value;
  return {};
}

Expected<ComfyWorkflow> LoadComfyWorkflow(const fs::path& table_path, const std::string& name) {
  auto corrupt = [&](const fs::path& file, const std::string& why) -> Expected<ComfyWorkflow> {
    return MakeError(ErrorCode::kCorruptData, "'" + file.string() + "' " + why);
  };
  auto table_text = ReadFileToString(table_path);
  if (!table_text) return tl::unexpected<Error>(table_text.error());
  const auto table = nlohmann::json::parse(*table_text, nullptr, false);
  if (table.is_discarded() || !table.is_object() || !table.contains("workflows") ||
      !table["workflows"].is_object()) {
    return corrupt(table_path, "is not a workflow table (an object with \"workflows\")");
  }
  const auto& workflows = table["workflows"];
  if (!workflows.contains(name)) {
    std::string known;
    for (const auto& [key, value] : workflows.items()) known += (known.empty() ? "" : ", ") + key;
    return MakeError(ErrorCode::kNotFound,
                     "there is no ComfyUI workflow '" + name + "'; known workflows: " + known);
  }
  const auto& entry = workflows[name];
  ComfyWorkflow workflow;
  workflow.name = name;
  try {
    workflow.output = entry.at("output").get<std::string>();
    const fs::path graph_path = table_path.parent_path() / entry.at("file").get<std::string>();
    auto graph_text = ReadFileToString(graph_path);
    if (!graph_text) return tl::unexpected<Error>(graph_text.error());
    workflow.graph = nlohmann::json::parse(*graph_text, nullptr, false);
    if (workflow.graph.is_discarded() || !workflow.graph.is_object()) {
      return corrupt(graph_path, "is not an API-format ComfyUI workflow (a JSON object of nodes)");
    }
    for (const auto& [logical, targets] : entry.at("inputs").items()) {
      for (const auto& target : targets) {
        const std::string node = target.at(0).get<std::string>();
        const std::string key = target.at(1).get<std::string>();
        if (!workflow.graph.contains(node) || !workflow.graph[node].contains("inputs") ||
            !workflow.graph[node]["inputs"].contains(key)) {
          return corrupt(graph_path, "has no input '" + key + "' on node " + node + ", which " +
                                         table_path.filename().string() + " maps '" + logical +
                                         "' to");
        }
        workflow.inputs[logical].emplace_back(node, key);
      }
    }
  } catch (const nlohmann::json::exception& e) {
    return corrupt(table_path, "has a malformed entry for '" + name + "': " + e.what());
  }
  if (workflow.output != "image" && workflow.output != "video") {
    return corrupt(table_path, "gives workflow '" + name + "' an output other than image or video");
  }
  return workflow;
}

Expected<ComfyWorkflow> LoadShippedComfyWorkflow(const std::string& name) {
  auto table = FindResource("comfyui/workflows.json");
  if (!table) return tl::unexpected<Error>(table.error());
  return LoadComfyWorkflow(*table, name);
}

}  // namespace swan::video
