#include "core/pipeline/stage.h"

#include <algorithm>
#include <cassert>

namespace swan::pipeline {

const StageInput& StageContext::Input(std::string_view stage) const {
  const auto it = std::find_if(inputs.begin(), inputs.end(),
                               [&](const StageInput& input) { return input.stage == stage; });
  assert(it != inputs.end() && "stage reads an input it did not declare");
  return *it;
}

const StageBackend* StageDefinition::FindBackend(std::string_view backend) const {
  for (const auto& b : backends) {
    if (b.name == backend) return &b;
  }
  return nullptr;
}

Expected<void> StageRegistry::Add(StageDefinition stage) {
  if (stage.name.empty()) return MakeError(ErrorCode::kInvalidArgument, "a stage needs a name");
  if (Find(stage.name)) {
    return MakeError(ErrorCode::kInvalidArgument, "stage '" + stage.name + "' is registered twice");
  }
  for (const auto& input : stage.inputs) {
    if (!Find(input)) {
      return MakeError(ErrorCode::kInvalidArgument, "stage '" + stage.name + "' reads '" + input +
                                                        "', which is not registered before it");
    }
  }
  if (!stage.params.Group().empty() && stage.params.Group() != stage.name) {
    return MakeError(ErrorCode::kInvalidArgument,
                     "stage '" + stage.name + "' has parameters of group '" + stage.params.Group() +
                         "'; the group must equal the stage name");
  }
  if (stage.params.Group().empty()) stage.params = ParamSchema(stage.name, stage.params.Params());
  if (stage.IsAvailable()) {
    if (stage.default_backend.empty()) stage.default_backend = stage.backends.front().name;
    if (!stage.FindBackend(stage.default_backend)) {
      return MakeError(ErrorCode::kInvalidArgument,
                       "stage '" + stage.name + "' has default backend '" + stage.default_backend +
                           "', which it does not declare");
    }
  }
  stages_.push_back(std::move(stage));
  return {};
}

Expected<void> StageRegistry::AddBackend(std::string_view stage, StageBackend backend,
                                         bool make_default) {
  const int i = IndexOf(stage);
  if (i < 0) {
    return MakeError(ErrorCode::kInvalidArgument,
                     "cannot attach a backend to unknown stage '" + std::string(stage) + "'");
  }
  StageDefinition& definition = stages_[static_cast<std::size_t>(i)];
  if (definition.FindBackend(backend.name)) {
    return MakeError(ErrorCode::kInvalidArgument, "stage '" + definition.name +
                                                      "' already has a backend '" + backend.name +
                                                      "'");
  }
  if (make_default || definition.backends.empty()) definition.default_backend = backend.name;
  definition.backends.push_back(std::move(backend));
  return {};
}

const StageDefinition* StageRegistry::Find(std::string_view name) const {
  const int i = IndexOf(name);
  return i < 0 ? nullptr : &stages_[static_cast<std::size_t>(i)];
}

int StageRegistry::IndexOf(std::string_view name) const {
  for (std::size_t i = 0; i < stages_.size(); ++i) {
    if (stages_[i].name == name) return static_cast<int>(i);
  }
  return -1;
}

std::string StageRegistry::NameList() const {
  std::string out;
  for (const auto& s : stages_) out += (out.empty() ? "" : ", ") + s.name;
  return out;
}

Expected<const StageDefinition*> StageRegistry::Require(std::string_view name) const {
  if (const StageDefinition* stage = Find(name)) return stage;
  return MakeError(ErrorCode::kNotFound,
                   "there is no stage '" + std::string(name) + "'; the stages are: " + NameList());
}

}  // namespace swan::pipeline
