#include "app/cli/commands.h"

#include <cstdio>
#include <iostream>
#include <nlohmann/json.hpp>

#include "app/cli/clip_project.h"
#include "app/cli/terminal_observer.h"
#include "core/pipeline/pipeline.h"
#include "core/pipeline/project.h"

namespace swan::cli {
namespace fs = std::filesystem;
using pipeline::Project;
using pipeline::StageRegistry;

namespace {

Expected<void> ApplyOverrides(Project& project, const std::optional<std::string>& prompt,
                              const std::vector<ParamOverride>& overrides) {
  if (prompt) {
    if (auto ok = project.Set("project.prompt", *prompt); !ok) return ok;
  }
  for (const auto& o : overrides) {
    if (auto ok = project.SetFromText(o.name, o.value); !ok) return ok;
  }
  return {};
}

// Opens the project, or starts one with defaults (not yet saved) when the folder has no
// project.json.
Expected<Project> OpenOrDefaults(const StageRegistry& registry, const fs::path& dir,
                                 bool& created) {
  std::error_code ec;
  created = !fs::exists(dir / pipeline::kProjectFileName, ec);
  if (created) return Project::Defaults(registry, dir);
  return Project::Open(registry, dir);
}

nlohmann::json ReportJson(const pipeline::StageReport& r) {
  nlohmann::json j = {{"stage", r.stage},
                      {"status", pipeline::StageStatusName(r.status)},
                      {"diagnostics", r.diagnostics}};
  if (r.status != pipeline::StageStatus::kUnavailable) {
    j["backend"] = r.backend;
    j["key"] = r.key;
    j["dir"] = r.dir.string();
    j["content_hash"] = r.content_hash;
    j["seconds"] = r.seconds;
    j["replaced_corrupt"] = r.replaced_corrupt;
  }
  return j;
}

std::string JoinNames(const std::vector<std::string>& names) {
  std::string out;
  for (const auto& n : names) out += (out.empty() ? "" : ", ") + n;
  return out;
}

nlohmann::json ParamJson(const ParamInfo& p, const std::string& group) {
  nlohmann::json j = {{"name", group + "." + p.name},
                      {"flag", "--" + group + "." + p.CliName()},
                      {"type", ParamTypeName(p.type)},
                      {"unit", p.unit},
                      {"default", p.default_value},
                      {"allowed", p.AllowedText()},
                      {"doc", p.doc}};
  if (p.min) j["min"] = *p.min;
  if (p.max) j["max"] = *p.max;
  if (!p.choices.empty()) j["choices"] = p.choices;
  return j;
}

}  // namespace

Expected<std::vector<ParamOverride>> ParseOverrides(const std::vector<std::string>& extras) {
  std::vector<ParamOverride> out;
  for (std::size_t i = 0; i < extras.size(); ++i) {
    const std::string& arg = extras[i];
    if (!arg.starts_with("--") || arg.find('.') == std::string::npos) {
      return MakeError(ErrorCode::kInvalidArgument,
                       "unexpected argument '" + arg +
                           "'; parameters are written --<group>.<name>=<value>, e.g. "
                           "--project.seed=7 (see `swan params`)");
    }
    const auto eq = arg.find('=');
    if (eq != std::string::npos) {
      out.push_back({arg.substr(2, eq - 2), arg.substr(eq + 1)});
    } else if (i + 1 < extras.size() && !extras[i + 1].starts_with("--")) {
      out.push_back({arg.substr(2), extras[i + 1]});
      ++i;
    } else {
      return MakeError(ErrorCode::kInvalidArgument,
                       "parameter '" + arg + "' has no value; write " + arg + "=<value>");
    }
  }
  return out;
}

int ReportError(const GlobalOptions& global, const Error& error) {
  std::fprintf(stderr, "swan: error: %s\n", error.message.c_str());
  if (global.json) {
    std::cout << nlohmann::json{{"error",
                                 {{"code", ErrorCodeName(error.code)}, {"message", error.message}}}}
                     .dump(2)
              << "\n";
  }
  return ExitStatusFor(error.code);
}

int RunPipelineCommand(const StageRegistry& registry, const GlobalOptions& global,
                       const RunOptions& options) {
  bool created = false;
  auto project = OpenOrDefaults(registry, options.project_dir, created);
  if (!project) return ReportError(global, project.error());
  std::optional<std::string> prompt = options.prompt;
  if (options.clip) {
    if (auto ok = ApplyClipSettings(*project, *options.clip, /*set_prompt=*/!prompt); !ok) {
      return ReportError(global, ok.error().WithContext("--clip"));
    }
  }
  if (auto ok = ApplyOverrides(*project, prompt, options.overrides); !ok) {
    return ReportError(global, ok.error());
  }
  if (options.video_file) {
    std::error_code ec;
    const fs::path absolute = fs::absolute(*options.video_file, ec);
    if (!fs::is_regular_file(absolute, ec)) {
      return ReportError(global,
                         Error{ErrorCode::kNotFound,
                               "--video " + options.video_file->string() + ": no such file"});
    }
    for (const auto& [name, value] :
         {std::pair<std::string, nlohmann::json>{"video.backend", "import"},
          {"video.import_path", absolute.string()}}) {
      if (auto ok = project->Set(name, value); !ok) return ReportError(global, ok.error());
    }
  }
  if (auto saved = project->Save(); !saved) return ReportError(global, saved.error());

  if (!global.quiet) {
    std::fprintf(stderr, "SWAN Studio: %s project %s\n  prompt: \"%s\"  seed: %lld  drones: %d\n",
                 created ? "created" : "opened", options.project_dir.string().c_str(),
                 project->Settings().prompt.c_str(),
                 static_cast<long long>(project->Settings().seed), project->Settings().drones);
  }
  TerminalObserver observer(stderr, global.quiet);
  pipeline::RunRequest request{options.from, options.to, options.force};
  auto summary = pipeline::RunPipeline(registry, *project, request, observer);
  if (!summary) return ReportError(global, summary.error());
  // Parameters a stage changed upstream (the planner's "track again with fewer points") are
  // saved, so the project states what was run and the next run hits the cache.
  if (auto saved = SaveAdjustments(*project, *summary, !global.quiet); !saved) {
    return ReportError(global, saved.error());
  }

  if (!summary->Complete()) {
    std::fprintf(stderr,
                 "The pipeline stopped before stage '%s': these stages are not implemented in this "
                 "build yet: %s.\n",
                 summary->unavailable.front().c_str(), JoinNames(summary->unavailable).c_str());
    if (summary->stages.size() <= 1) {
      std::fprintf(stderr, "No artifact was produced; project settings are in %s.\n",
                   (options.project_dir / pipeline::kProjectFileName).string().c_str());
    }
  } else if (!global.quiet) {
    std::fprintf(stderr, "Done: every requested stage ran; artifacts are under %s.\n",
                 project->CacheDir().string().c_str());
  }
  if (global.json) {
    nlohmann::json stages = nlohmann::json::array();
    for (const auto& r : summary->stages) {
      nlohmann::json j = ReportJson(r);
      const auto* stage = registry.Find(r.stage);
      if (stage && stage->describe && r.status != pipeline::StageStatus::kUnavailable) {
        auto artifact = stage->describe(r.dir);
        j["artifact"] = artifact ? *artifact : nlohmann::json{{"error", artifact.error().message}};
      }
      stages.push_back(std::move(j));
    }
    std::cout << nlohmann::json{{"project", options.project_dir.string()},
                                {"complete", summary->Complete()},
                                {"unavailable", summary->unavailable},
                                {"stages", stages}}
                     .dump(2)
              << "\n";
  }
  return 0;
}

int ParamsCommand(const StageRegistry& registry, const GlobalOptions& global,
                  const std::string& group) {
  std::vector<std::pair<std::string, const ParamSchema*>> groups;
  groups.emplace_back("project", &pipeline::ProjectSettingsTable().Schema());
  for (const auto& stage : registry.Stages()) groups.emplace_back(stage.name, &stage.params);
  if (!group.empty()) {
    std::erase_if(groups, [&](const auto& g) { return g.first != group; });
    if (groups.empty()) {
      return ReportError(global, Error{ErrorCode::kNotFound,
                                       "there is no parameter group '" + group +
                                           "'; groups are: project, " + registry.NameList()});
    }
  }
  if (global.json) {
    nlohmann::json out = nlohmann::json::array();
    for (const auto& [name, schema] : groups) {
      nlohmann::json g = {{"group", name}, {"params", nlohmann::json::array()}};
      if (const auto* stage = registry.Find(name)) {
        g["title"] = stage->title;
        g["available"] = stage->IsAvailable();
        g["backends"] = nlohmann::json::array();
        for (const auto& b : stage->backends)
          g["backends"].push_back({{"name", b.name}, {"doc", b.doc}});
      }
      for (const auto& p : schema->Params()) g["params"].push_back(ParamJson(p, name));
      out.push_back(g);
    }
    std::cout << out.dump(2) << "\n";
    return 0;
  }
  for (const auto& [name, schema] : groups) {
    const auto* stage = registry.Find(name);
    std::printf("%s%s%s\n", name.c_str(), stage ? " - " : " - project settings",
                stage ? stage->title.c_str() : "");
    if (stage && !stage->IsAvailable()) std::printf("  (not available in this build yet)\n");
    if (stage) {
      for (const auto& b : stage->backends) {
        std::printf("  backend %-12s %s%s\n", b.name.c_str(), b.doc.c_str(),
                    b.name == stage->default_backend ? " (default)" : "");
      }
    }
    for (const auto& p : schema->Params()) {
      std::string def = p.default_value.dump();
      if (def.size() > 40) def = def.substr(0, 37) + "...";
      std::printf("  --%s.%-22s default %-12s %s\n      %s\n", name.c_str(), p.CliName().c_str(),
                  def.c_str(), p.AllowedText().c_str(), p.doc.c_str());
    }
  }
  return 0;
}

int ProjectInitCommand(const StageRegistry& registry, const GlobalOptions& global,
                       const InitOptions& options) {
  std::error_code ec;
  const fs::path file = options.project_dir / pipeline::kProjectFileName;
  if (fs::exists(file, ec)) {
    return ReportError(global, Error{ErrorCode::kInvalidArgument,
                                     "'" + file.string() +
                                         "' already exists; edit it, or choose an empty folder"});
  }
  // Every override is validated before anything is written, so a bad value leaves no file.
  Project project = Project::Defaults(registry, options.project_dir);
  if (auto ok = ApplyOverrides(project, options.prompt, options.overrides); !ok) {
    return ReportError(global, ok.error());
  }
  if (auto saved = project.Save(); !saved) return ReportError(global, saved.error());
  if (global.json) {
    std::cout << project.ToJson().dump(2) << "\n";
  } else if (!global.quiet) {
    std::fprintf(stderr, "Created %s\n", file.string().c_str());
  }
  return 0;
}

int ProjectShowCommand(const StageRegistry& registry, const GlobalOptions& global,
                       const fs::path& project_dir) {
  auto project = Project::Open(registry, project_dir);
  if (!project) return ReportError(global, project.error());
  const auto cached = pipeline::CachedStages(registry, *project);
  auto cached_report = [&](const std::string& stage) -> const pipeline::StageReport* {
    for (const auto& r : cached) {
      if (r.stage == stage) return &r;
    }
    return nullptr;
  };
  if (global.json) {
    nlohmann::json out = project->ToJson();
    nlohmann::json status = nlohmann::json::object();
    for (const auto& stage : registry.Stages()) {
      const auto* r = cached_report(stage.name);
      status[stage.name] = {{"available", stage.IsAvailable()},
                            {"cached", r != nullptr},
                            {"dir", r ? r->dir.string() : ""}};
    }
    out["status"] = status;
    std::cout << out.dump(2) << "\n";
    return 0;
  }
  const auto& s = project->Settings();
  std::printf("project  %s\nprompt   \"%s\"\nseed     %lld\ndrones   %d\n\nstages\n",
              project_dir.string().c_str(), s.prompt.c_str(), static_cast<long long>(s.seed),
              s.drones);
  for (const auto& stage : registry.Stages()) {
    const auto* r = cached_report(stage.name);
    const std::string state = !stage.IsAvailable() ? "not available in this build"
                              : r                  ? "cached: " + r->dir.string()
                                                   : "not run for the current settings";
    const std::string backend = project->Stage(stage.name).backend;
    std::printf("  %-9s %-20s %-12s %s\n", stage.name.c_str(), stage.title.c_str(),
                backend.empty() ? "-" : backend.c_str(), state.c_str());
  }
  return 0;
}

}  // namespace swan::cli
