// A project is a folder: project.json (prompt, seed, every stage's backend and parameters) and
// cache/<stage>-<hash>/ artifacts (DESIGN.md §4).
//
// project.json:
//   {"format": "swan-project", "version": 1,
//    "project": {"prompt": ..., "seed": 1, "drones": 500},
//    "stages": {"track": {"backend": "adaptive", "params": {"repel_weight": 0.37, ...}}, ...}}
// Loading validates every value against the registry's schemas and fills defaults for missing
// keys; unknown stages, unknown keys, wrong types and out-of-range values are errors that name
// the file and the field. Saving writes every value (defaults included) atomically.
#pragma once

#include <filesystem>
#include <map>
#include <nlohmann/json.hpp>
#include <string>
#include <string_view>

#include "core/common/error.h"
#include "core/pipeline/project_settings.h"
#include "core/pipeline/stage.h"

namespace swan::pipeline {

inline constexpr std::string_view kProjectFileName = "project.json";
inline constexpr std::string_view kCacheDirName = "cache";

struct StageSettings {
  std::string backend;    // empty when the stage has no backend in this build
  nlohmann::json params;  // complete, validated
};

class Project {
 public:
  // `registry` must outlive the Project.
  // A project with default settings for every registered stage, not yet on disk.
  static Project Defaults(const StageRegistry& registry, std::filesystem::path dir);
  // Writes a new project folder; kInvalidArgument if `dir` already holds a project.json.
  static Expected<Project> Create(const StageRegistry& registry, std::filesystem::path dir,
                                  const ProjectSettings& settings);
  // Reads and validates dir/project.json.
  static Expected<Project> Open(const StageRegistry& registry, std::filesystem::path dir);
  // Parses a project.json document; `source` names it in error messages.
  static Expected<Project> FromJson(const StageRegistry& registry, std::filesystem::path dir,
                                    const nlohmann::json& document, std::string_view source);

  [[nodiscard]] nlohmann::json ToJson() const;
  // Atomic write of dir/project.json.
  [[nodiscard]] Expected<void> Save() const;

  [[nodiscard]] const std::filesystem::path& Dir() const { return dir_; }
  [[nodiscard]] std::filesystem::path CacheDir() const { return dir_ / kCacheDirName; }
  [[nodiscard]] const ProjectSettings& Settings() const { return settings_; }
  [[nodiscard]] const StageSettings& Stage(std::string_view stage) const;

  // Sets one value by dotted name: "project.seed", "track.repel_weight" or "track.repel-weight",
  // or "<stage>.backend". Validates against the schema; on failure nothing changes.
  Expected<void> Set(std::string_view dotted_name, const nlohmann::json& value);
  // The same from command-line text ("0.4", "true", "dis").
  Expected<void> SetFromText(std::string_view dotted_name, std::string_view text);

 private:
  Project(const StageRegistry& registry, std::filesystem::path dir);

  const StageRegistry* registry_;
  std::filesystem::path dir_;
  ProjectSettings settings_;
  std::map<std::string, StageSettings, std::less<>> stages_;
};

}  // namespace swan::pipeline
