// The one orchestrator: runs a project's stages in order with caching, progress, cancellation and
// diagnostics. The GUI and the CLI are thin peers that call RunPipeline and render its events.
//
// Cache key of a stage = hash(stage name, backend name and version, validated params, project
// settings, and the content hashes of its input artifacts). Hashing the *content* of upstream
// artifacts, not their keys, means a change that leaves an upstream artifact identical does not
// invalidate what follows. Changing a stage's parameters therefore re-runs that stage and the
// stages after it; everything before it is a cache hit.
#pragma once

#include <optional>
#include <string>
#include <vector>

#include "core/common/diagnostic.h"
#include "core/common/error.h"
#include "core/common/log.h"
#include "core/common/progress.h"
#include "core/pipeline/project.h"
#include "core/pipeline/stage.h"

namespace swan::pipeline {

enum class StageStatus {
  kComputed,     // ran and committed a new artifact
  kCacheHit,     // a verified artifact with the same key was reused
  kUnavailable,  // no backend in this build; the run stopped here
};

std::string_view StageStatusName(StageStatus status);

struct StageReport {
  std::string stage;
  StageStatus status = StageStatus::kComputed;
  std::string backend;
  std::string key;
  std::filesystem::path dir;  // the artifact directory (empty when unavailable)
  std::string content_hash;
  double seconds = 0.0;           // compute time (of the original computation for a cache hit)
  bool replaced_corrupt = false;  // a corrupt cached artifact was found and recomputed
  Diagnostics diagnostics;
};

struct RunSummary {
  std::vector<StageReport> stages;
  // Stages in the requested range that this build cannot run (no backend). When non-empty the
  // run stopped at the first of them.
  std::vector<std::string> unavailable;
  // Parameters a stage asked to change upstream (StageOutcome::retry), in the order applied.
  // The stages after the change ran with them; callers save them into the project.
  std::vector<UpstreamRetry> adjustments;
  [[nodiscard]] bool Complete() const { return unavailable.empty(); }
};

struct RunRequest {
  // Inclusive range by stage name; empty means the first / the last stage.
  std::string from;
  std::string to;
  // `from` set: the stages before it must come from the cache (they are never computed), and
  // `from` and the stages after it are recomputed. This is "re-run from here".
  // force: recompute every stage in the range, ignoring the cache.
  bool force = false;
  // How many UpstreamRetry requests one run honours before failing with kInfeasible.
  int max_retries = 4;
};

// Receives pipeline events; called from the thread that calls RunPipeline, except OnProgress,
// which may come from worker threads (calls are serialised by the pipeline).
class PipelineObserver {
 public:
  virtual ~PipelineObserver() = default;
  virtual void OnStageStarted(const StageDefinition& /*stage*/, int /*index*/, int /*count*/) {}
  virtual void OnProgress(const StageDefinition& /*stage*/, double /*fraction*/,
                          std::string_view /*message*/) {}
  virtual void OnStageFinished(const StageReport& /*report*/) {}
  virtual void OnLog(LogLevel /*level*/, std::string_view /*message*/) {}
};

// Runs `request` over `project`. Errors: kNotFound for an unknown stage name or a missing
// upstream artifact with `from`; kUnavailable when `from` names a stage without a backend;
// kCancelled when `cancel` fires; otherwise the failing stage's error, prefixed with its name.
// An artifact is committed only when its stage succeeded.
Expected<RunSummary> RunPipeline(const StageRegistry& registry, const Project& project,
                                 const RunRequest& request, PipelineObserver& observer,
                                 const CancelToken& cancel = {});

// The cache key for `stage` given its input artifacts' content hashes (exposed for tests and
// `swan project show`).
// `external` is the backend's fingerprint of outside inputs ("" when it has none).
std::string StageKey(const StageDefinition& stage, const StageSettings& settings,
                     const ProjectSettings& project, const std::vector<StageInput>& inputs,
                     const std::string& external = {});

// The status of every stage without running anything: for each stage in order, the verified
// cached artifact if its inputs are cached too. Stops at the first stage that is not cached.
std::vector<StageReport> CachedStages(const StageRegistry& registry, const Project& project);

}  // namespace swan::pipeline
