#include "app/cli/clip_project.h"

#include <cstdio>

#include "core/studio/studio_scene.h"

namespace swan::cli {
namespace fs = std::filesystem;

Expected<ClipSettingsResult> ClipSettings(const std::string& name) {
  auto studio_params = studio::StudioClipParams(name);
  if (!studio_params) return tl::unexpected(studio_params.error());
  auto prompt = studio::StudioClipPrompt(name);
  if (!prompt) return tl::unexpected(prompt.error());
  const nlohmann::json all = studio::StudioParamTable().ToJson(*studio_params);
  ClipSettingsResult out;
  out.params = {{"backend", "studio"}, {"studio_from_prompt", false}};
  for (const char* key : {"subject", "mocap_file", "mocap_start_s", "background"}) {
    out.params[key] = all.at(key);
  }
  out.prompt = *prompt;
  return out;
}

Expected<void> ApplyClipSettings(pipeline::Project& project, const std::string& clip,
                                 bool set_prompt) {
  auto settings = ClipSettings(clip);
  if (!settings) return tl::unexpected(settings.error());
  for (const auto& [name, value] : settings->params.items()) {
    if (auto ok = project.Set("video." + name, value); !ok) return ok;
  }
  if (set_prompt) return project.Set("project.prompt", settings->prompt);
  return {};
}

Expected<void> SaveAdjustments(pipeline::Project& project, const pipeline::RunSummary& summary,
                               bool log) {
  if (summary.adjustments.empty()) return {};
  for (const auto& adjustment : summary.adjustments) {
    if (auto ok = project.Set(adjustment.stage + "." + adjustment.param, adjustment.value); !ok) {
      return ok;
    }
    if (log) {
      std::fprintf(stderr, "Saved %s.%s = %s in the project (%s).\n", adjustment.stage.c_str(),
                   adjustment.param.c_str(), adjustment.value.dump().c_str(),
                   adjustment.reason.c_str());
    }
  }
  return project.Save();
}

Expected<pipeline::StageReport> ClipProjectRun::Report(const std::string& name) const {
  for (const auto& r : summary.stages) {
    if (r.stage == name) return r;
  }
  return MakeError(ErrorCode::kInternal, "the pipeline ran no '" + name + "' stage");
}

nlohmann::json ClipProjectRun::StageSecondsJson() const {
  nlohmann::json out = nlohmann::json::object();
  for (const auto& r : summary.stages) out[r.stage] = r.seconds;
  return out;
}

std::string ClipProjectRun::StageSecondsText() const {
  std::string text;
  for (const auto& r : summary.stages) {
    char part[96];
    std::snprintf(part, sizeof part, "%s%s %.1f s", text.empty() ? "" : ", ", r.stage.c_str(),
                  r.seconds);
    text += part;
  }
  return text;
}

Expected<ClipProjectRun> RunClipProject(const pipeline::StageRegistry& registry,
                                        const std::string& clip, int drones, const fs::path& dir,
                                        const std::string& to_stage) {
  std::error_code ec;
  const bool exists = fs::exists(dir / pipeline::kProjectFileName, ec);
  auto project =
      exists ? pipeline::Project::Open(registry, dir) : pipeline::Project::Defaults(registry, dir);
  if (!project) return tl::unexpected(project.error());
  if (auto ok = ApplyClipSettings(*project, clip, /*set_prompt=*/true); !ok) {
    return tl::unexpected(ok.error().WithContext("--clip"));
  }
  if (auto ok = project->Set("project.drones", drones); !ok) {
    return tl::unexpected(ok.error().WithContext("--drones"));
  }
  if (auto saved = project->Save(); !saved) return tl::unexpected(saved.error());
  pipeline::RunRequest request;
  request.to = to_stage;
  pipeline::PipelineObserver silent;
  auto summary = pipeline::RunPipeline(registry, *project, request, silent);
  if (!summary) return tl::unexpected(summary.error());
  if (auto saved = SaveAdjustments(*project, *summary, /*log=*/false); !saved) {
    return tl::unexpected(saved.error());
  }
  if (!summary->Complete()) {
    return MakeError(ErrorCode::kUnavailable,
                     "stage '" + summary->unavailable.front() +
                         "' is not implemented in this build; the bench needs every stage up to '" +
                         to_stage + "'");
  }
  return ClipProjectRun{std::move(*project), std::move(*summary)};
}

Expected<ClipProjectRun> RunBenchClipProject(const pipeline::StageRegistry& registry,
                                             const std::string& bench, const std::string& clip,
                                             int drones, const std::string& project_dir,
                                             const std::string& to_stage, bool quiet) {
  const fs::path dir = project_dir.empty()
                           ? fs::path("out") / "bench" / (clip + "-" + std::to_string(drones) + "d")
                           : fs::path(project_dir);
  if (!quiet) {
    std::fprintf(stderr, "bench %s: running the pipeline for clip '%s' up to '%s' in %s ...\n",
                 bench.c_str(), clip.c_str(), to_stage.c_str(), dir.string().c_str());
  }
  return RunClipProject(registry, clip, drones, dir, to_stage);
}

}  // namespace swan::cli
