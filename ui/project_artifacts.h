// What the window shows of a project's cached artifacts, loaded with the same core loaders as
// `swan render` and `swan export` use: the planned show (the `plan` artifact's ShowPlan), the
// flyable show and its certificate (the `safety` artifact), the source video, masks and tracks
// (`video`, `segment`, `track` artifacts), the export folder, and every stage's diagnostics.
//
// Loading reads files only; it never runs a stage. Callers pass the stage reports of a run
// (PipelineRunner::LastReports) or of pipeline::CachedStages.
#pragma once

#include <filesystem>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "core/common/diagnostic.h"
#include "core/common/error.h"
#include "core/model/safety_certificate.h"
#include "core/model/show.h"
#include "core/model/show_plan.h"
#include "core/model/track_set.h"
#include "core/pipeline/pipeline.h"

namespace swan::ui {

// The source clip as the artifact describes it (video.json): frames are read on demand.
struct SourceClip {
  std::filesystem::path dir;  // the `video` artifact
  int width = 0;
  int height = 0;
  int frame_count = 0;
  double fps = 0.0;
  [[nodiscard]] double DurationS() const { return fps > 0.0 ? frame_count / fps : 0.0; }
  // frames/NNNNNN.png of frame `index` (clamped to the clip).
  [[nodiscard]] std::filesystem::path FramePath(int index) const;
};

struct StageDiagnostic {
  std::string stage;
  Diagnostic diagnostic;
};

struct ProjectArtifacts {
  // Each stage's artifact folder, by stage name, for the stages the reports cover.
  std::vector<std::pair<std::string, std::filesystem::path>> dirs;
  std::shared_ptr<const Show> plan;  // the unconstrained formation (ShowPlan::show)
  // The plan's time map (ShowPlan::time_map): which video frame the formation depicts when;
  // the safe show keeps the plan's timing. Empty for a plan saved without one.
  std::vector<TimeMapKnot> time_map;
  std::shared_ptr<const Show> safe;  // the flyable show (SafeShow::show)
  std::optional<SafetyCertificate> certificate;
  std::optional<SourceClip> clip;
  std::filesystem::path masks_dir;  // the `segment` artifact (masks/NNNNNN.png); empty if none
  std::shared_ptr<const TrackSet> tracks;
  std::filesystem::path export_dir;          // the `export` artifact; empty if none
  std::vector<StageDiagnostic> diagnostics;  // in stage order

  [[nodiscard]] std::filesystem::path DirOf(std::string_view stage) const;
};

// Loads what `reports` point at. A missing or unreadable artifact is an error naming it (the
// reports come from verified cache entries, so this means the cache changed underneath).
Expected<ProjectArtifacts> LoadProjectArtifacts(const std::vector<pipeline::StageReport>& reports);

// Copies the files of the `export` artifact in `export_dir` (everything but the cache's
// manifest.json: the files `swan export` writes, export.json included) into `target`, creating
// it. Files already there with the same names are replaced. kIo naming the file.
Expected<int> CopyExportFiles(const std::filesystem::path& export_dir,
                              const std::filesystem::path& target);

}  // namespace swan::ui
