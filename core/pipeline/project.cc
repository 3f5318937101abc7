#include "core/pipeline/project.h"

#include <cassert>

#include "core/common/atomic_file.h"

namespace swan::pipeline {
namespace fs = std::filesystem;
namespace {

constexpr std::string_view kFormat = "swan-project";
constexpr int kVersion = 1;

}  // namespace

Project::Project(const StageRegistry& registry, fs::path dir)
    : registry_(&registry), dir_(std::move(dir)) {}

Project Project::Defaults(const StageRegistry& registry, fs::path dir) {
  Project project(registry, std::move(dir));
  for (const auto& stage : registry.Stages()) {
    project.stages_[stage.name] =
        StageSettings{stage.IsAvailable() ? stage.default_backend : "", stage.params.Defaults()};
  }
  return project;
}

Expected<Project> Project::Create(const StageRegistry& registry, fs::path dir,
                                  const ProjectSettings& settings) {
  std::error_code ec;
  if (fs::exists(dir / kProjectFileName, ec)) {
    return MakeError(ErrorCode::kInvalidArgument,
                     "'" + (dir / kProjectFileName).string() +
                         "' already exists; open it instead, or choose an empty folder");
  }
  Project project = Defaults(registry, std::move(dir));
  // Round-trip through the schema so an invalid value given in code is caught here too.
  auto checked =
      ProjectSettingsTable().FromJson(ProjectSettingsTable().ToJson(settings), "project");
  if (!checked) return tl::unexpected<Error>(checked.error());
  project.settings_ = *checked;
  if (auto saved = project.Save(); !saved) return tl::unexpected<Error>(saved.error());
  return project;
}

Expected<Project> Project::Open(const StageRegistry& registry, fs::path dir) {
  const fs::path file = dir / kProjectFileName;
  auto text = ReadFileToString(file);
  if (!text) {
    if (text.error().code == ErrorCode::kNotFound) {
      return MakeError(ErrorCode::kNotFound, "'" + dir.string() +
                                                 "' is not a SWAN project (no project.json); "
                                                 "create one with `swan project init " +
                                                 dir.string() + "`");
    }
    return tl::unexpected<Error>(text.error());
  }
  nlohmann::json document = nlohmann::json::parse(*text, nullptr, /*allow_exceptions=*/false);
  if (document.is_discarded()) {
    return MakeError(ErrorCode::kInvalidParams,
                     "'" + file.string() +
                         "' is not valid JSON; fix the syntax or recreate it "
                         "with `swan project init`");
  }
  return FromJson(registry, std::move(dir), document, file.string());
}

Expected<Project> Project::FromJson(const StageRegistry& registry, fs::path dir,
                                    const nlohmann::json& document, std::string_view source) {
  const std::string where(source);
  auto fail = [&](const std::string& message) -> Expected<Project> {
    return MakeError(ErrorCode::kInvalidParams, where + ": " + message);
  };
  if (!document.is_object()) return fail("the top level must be a JSON object");
  for (const auto& [key, value] : document.items()) {
    if (key != "format" && key != "version" && key != "project" && key != "stages") {
      return fail("unknown key '" + key + "'; known keys: format, version, project, stages");
    }
  }
  if (document.value("format", "") != kFormat) {
    return fail("\"format\" must be \"swan-project\"; this is not a SWAN project file");
  }
  if (!document.contains("version") || !document["version"].is_number_integer() ||
      document["version"].get<int>() != kVersion) {
    return fail("\"version\" must be 1 (this build reads project format version 1)");
  }

  Project project = Defaults(registry, std::move(dir));
  auto settings = ProjectSettingsTable().FromJson(
      document.contains("project") ? document["project"] : nlohmann::json::object(),
      where + ": project");
  if (!settings) return tl::unexpected<Error>(settings.error());
  project.settings_ = *settings;

  if (!document.contains("stages")) return project;
  const auto& stages = document["stages"];
  if (!stages.is_object()) return fail("\"stages\" must be an object keyed by stage name");
  for (const auto& [name, entry] : stages.items()) {
    const StageDefinition* stage = registry.Find(name);
    if (!stage) {
      return fail("stages has an unknown stage '" + name +
                  "'; the stages are: " + registry.NameList());
    }
    const std::string stage_where = where + ": stages." + name;
    if (!entry.is_object()) return fail("stages." + name + " must be an object");
    for (const auto& [key, value] : entry.items()) {
      if (key != "backend" && key != "params") {
        return fail("stages." + name + " has an unknown key '" + key +
                    "'; known keys: backend, params");
      }
    }
    StageSettings& settings_for_stage = project.stages_[name];
    if (entry.contains("backend") && !entry["backend"].is_null()) {
      if (!entry["backend"].is_string())
        return fail("stages." + name + ".backend must be a string");
      const std::string backend = entry["backend"].get<std::string>();
      if (!backend.empty()) {
        if (auto ok = project.Set(name + ".backend", backend); !ok) {
          return tl::unexpected<Error>(ok.error().WithContext(where));
        }
      }
    }
    auto params = stage->params.Normalize(entry.value("params", nlohmann::json::object()),
                                          stage_where + ".params");
    if (!params) return tl::unexpected<Error>(params.error());
    settings_for_stage.params = *params;
  }
  return project;
}

nlohmann::json Project::ToJson() const {
  nlohmann::json stages = nlohmann::json::object();
  for (const auto& stage : registry_->Stages()) {
    const StageSettings& s = Stage(stage.name);
    nlohmann::json entry = {{"params", s.params}};
    if (!s.backend.empty()) entry["backend"] = s.backend;
    stages[stage.name] = entry;
  }
  return nlohmann::json{{"format", kFormat},
                        {"version", kVersion},
                        {"project", ProjectSettingsTable().ToJson(settings_)},
                        {"stages", stages}};
}

Expected<void> Project::Save() const {
  return WriteFileAtomic(dir_ / kProjectFileName, ToJson().dump(2) + "\n");
}

const StageSettings& Project::Stage(std::string_view stage) const {
  const auto it = stages_.find(stage);
  assert(it != stages_.end() && "stage is not registered");
  return it->second;
}

Expected<void> Project::Set(std::string_view dotted_name, const nlohmann::json& value) {
  const auto dot = dotted_name.find('.');
  if (dot == std::string_view::npos) {
    return MakeError(ErrorCode::kInvalidArgument,
                     "'" + std::string(dotted_name) +
                         "' is not a parameter name; write <group>.<name>, e.g. project.seed");
  }
  const std::string group(dotted_name.substr(0, dot));
  const std::string name(dotted_name.substr(dot + 1));
  if (group == "project") {
    nlohmann::json values = ProjectSettingsTable().ToJson(settings_);
    const ParamInfo* info = ProjectSettingsTable().Schema().Find(name);
    values[info ? info->name : name] = value;  // an unknown key is reported with suggestions
    auto settings = ProjectSettingsTable().FromJson(values, "project");
    if (!settings) return tl::unexpected<Error>(settings.error());
    settings_ = *settings;
    return {};
  }
  auto stage = registry_->Require(group);
  if (!stage) {
    return MakeError(ErrorCode::kInvalidParams,
                     "'" + std::string(dotted_name) + "': unknown group '" + group +
                         "'; groups are: project, " + registry_->NameList());
  }
  StageSettings& settings = stages_[group];
  if (name == "backend") {
    if (!value.is_string() || !(*stage)->FindBackend(value.get<std::string>())) {
      std::string known;
      for (const auto& b : (*stage)->backends) known += (known.empty() ? "" : ", ") + b.name;
      return MakeError(ErrorCode::kInvalidParams,
                       group + ".backend = " + value.dump() + " is not available; " +
                           (known.empty() ? "this build has no backend for stage '" + group + "'"
                                          : "choose one of: " + known));
    }
    settings.backend = value.get<std::string>();
    return {};
  }
  nlohmann::json values = settings.params;
  const ParamInfo* info = (*stage)->params.Find(name);
  if (const RetiredParam* retired = info ? nullptr : (*stage)->params.FindRetired(name)) {
    return MakeError(ErrorCode::kInvalidParams,
                     group + "." + retired->name + " no longer exists: " + retired->note);
  }
  values[info ? info->name : name] = value;
  auto params = (*stage)->params.Normalize(values, group);
  if (!params) return tl::unexpected<Error>(params.error());
  settings.params = *params;
  return {};
}

Expected<void> Project::SetFromText(std::string_view dotted_name, std::string_view text) {
  const auto dot = dotted_name.find('.');
  if (dot == std::string_view::npos) return Set(dotted_name, nlohmann::json(std::string(text)));
  const std::string group(dotted_name.substr(0, dot));
  const std::string name(dotted_name.substr(dot + 1));
  if (name == "backend") return Set(dotted_name, nlohmann::json(std::string(text)));
  const ParamSchema* schema = nullptr;
  if (group == "project") {
    schema = &ProjectSettingsTable().Schema();
  } else if (const StageDefinition* stage = registry_->Find(group)) {
    schema = &stage->params;
  } else {
    return Set(dotted_name, nullptr);  // reports the unknown group
  }
  auto value = schema->ParseText(name, text);
  if (!value) return tl::unexpected<Error>(value.error());
  return Set(dotted_name, *value);
}

}  // namespace swan::pipeline
