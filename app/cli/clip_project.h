// Projects that film a named studio clip: the video settings `swan run --clip` applies, and a
// project folder run through the real pipeline for `swan bench <stage> --clip`, so a bench times
// its stage on exactly the artifacts the main job would hand it (segmentation, tracking and the
// planner's retries included) and a second bench run reuses the cached upstream stages.
#pragma once

#include <filesystem>
#include <nlohmann/json.hpp>
#include <string>

#include "core/common/error.h"
#include "core/pipeline/pipeline.h"
#include "core/pipeline/project.h"

namespace swan::cli {

struct ClipSettingsResult {
  nlohmann::json params;  // video-group parameters, without the "video." prefix
  std::string prompt;
};

// The video parameters that film a named studio clip: the studio backend, not taking the subject
// from the prompt, and the clip's subject, motion and set (sizes and frame count stay the
// project's). kInvalidArgument for an unknown clip, naming the ones there are.
Expected<ClipSettingsResult> ClipSettings(const std::string& name);

// Sets `clip`'s video parameters on `project` (and its prompt when `set_prompt`).
Expected<void> ApplyClipSettings(pipeline::Project& project, const std::string& clip,
                                 bool set_prompt);

// Saves into the project the parameters stages changed upstream during `summary` (the planner's
// "track again with fewer points"), so the project states what was run and the next run hits the
// cache. `log`: also print each on stderr.
Expected<void> SaveAdjustments(pipeline::Project& project, const pipeline::RunSummary& summary,
                               bool log);

struct ClipProjectRun {
  pipeline::Project project;
  pipeline::RunSummary summary;
  // The report of stage `name` in this run; kInternal when it did not run.
  [[nodiscard]] Expected<pipeline::StageReport> Report(const std::string& name) const;
  // Each stage's compute seconds (of the original computation for a cache hit), as JSON
  // {stage: s} and as text in pipeline order, "video 38.5 s, segment 19.1 s, ...".
  [[nodiscard]] nlohmann::json StageSecondsJson() const;
  [[nodiscard]] std::string StageSecondsText() const;
};

// Opens the project in `dir` (or creates it with defaults), films `clip` with `drones` drones,
// saves it, and runs the pipeline up to and including `to_stage` silently (the stages' warnings
// stay in their artifacts); parameters changed upstream are saved. Errors: the pipeline's (with the
// stage named), kInvalidArgument for a bad clip or drone count, kUnavailable when a stage up to
// `to_stage` has no backend in this build.
Expected<ClipProjectRun> RunClipProject(const pipeline::StageRegistry& registry,
                                        const std::string& clip, int drones,
                                        const std::filesystem::path& dir,
                                        const std::string& to_stage);

// For `swan bench <bench> --clip`: RunClipProject up to `to_stage` in `project_dir` (empty:
// out/bench/<clip>-<N>d), saying so on stderr first unless `quiet`.
Expected<ClipProjectRun> RunBenchClipProject(const pipeline::StageRegistry& registry,
                                             const std::string& bench, const std::string& clip,
                                             int drones, const std::string& project_dir,
                                             const std::string& to_stage, bool quiet);

}  // namespace swan::cli
