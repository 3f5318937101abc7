// What a pipeline stage is, as the orchestrator sees it.
//
// Each stage of DESIGN.md §1 is a typed pure function (e.g. TrackPoints) in its own folder; the
// StageDefinition is its adapter: it names the stage, its upstream stages, its parameter schema
// and its backends, and each backend's Run reads the upstream artifacts from their cache
// directories, calls the typed function, and writes its artifact into an empty output directory.
// The pipeline owns everything else: order, cache keys, atomic commits, progress, cancellation.
#pragma once

#include <filesystem>
#include <functional>
#include <nlohmann/json.hpp>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include "core/common/diagnostic.h"
#include "core/common/error.h"
#include "core/common/log.h"
#include "core/common/params.h"
#include "core/common/progress.h"
#include "core/pipeline/project_settings.h"

namespace swan::pipeline {

// A verified upstream artifact.
struct StageInput {
  std::string stage;
  std::filesystem::path dir;  // read-only: never modify an upstream artifact
  std::string content_hash;
};

struct StageContext {
  std::vector<StageInput> inputs;     // in StageDefinition::inputs order
  nlohmann::json params;              // complete and validated against the stage's schema
  ProjectSettings project;            // prompt, seed, drone count
  std::filesystem::path output_dir;   // empty; everything written here becomes the artifact
  std::filesystem::path project_dir;  // for resolving relative paths in parameters
  Progress progress;                  // carries the cancellation flag
  LogSink* log = nullptr;             // never null while a stage runs

  // The input produced by `stage`; asserts that the stage is one of the declared inputs.
  [[nodiscard]] const StageInput& Input(std::string_view stage) const;
};

// A stage's request to compute an upstream stage again with one parameter changed, then itself
// again: the paper's planning loop (too few drones for the formation -> track again with
// K_max - K_miss points). The pipeline discards what the requesting stage wrote, sets the
// parameter (RunSummary::adjustments tells the caller, who saves it into project.json so the
// project says what was run) and re-runs from `stage`.
struct UpstreamRetry {
  std::string stage;     // an upstream stage of the requester (one of its transitive inputs)
  std::string param;     // that stage's parameter, snake_case
  nlohmann::json value;  // its new value; validated like any other setting
  std::string reason;    // one sentence for the user
};

// What a backend returns besides the files it wrote.
struct StageOutcome {
  Diagnostics diagnostics;
  std::optional<UpstreamRetry> retry;  // set: nothing is committed; see UpstreamRetry
};

using StageRunFn = std::function<Expected<StageOutcome>(const StageContext&)>;

struct StageBackend {
  std::string name;  // "studio", "classical", ...
  std::string doc;   // one line
  // Bump when the backend's output for the same inputs changes, so old cache entries are not
  // reused.
  int version = 1;
  StageRunFn run;
  // Optional: a fingerprint of inputs from outside the pipeline (an imported file's content),
  // given the validated params and the project folder. It joins the cache key, so replacing the
  // file re-runs the stage. Errors (a missing file) fail the run before anything is computed.
  std::function<Expected<std::string>(const nlohmann::json& params,
                                      const std::filesystem::path& project_dir)>
      fingerprint;
};

struct StageDefinition {
  std::string name;                 // "track"; also the group name of its parameters
  std::string title;                // "Point tracking"
  std::string doc;                  // one sentence for `swan params` and the GUI
  std::vector<std::string> inputs;  // upstream stage names, each registered earlier
  ParamSchema params;
  std::vector<StageBackend> backends;  // empty: the stage is not available in this build
  std::string default_backend;         // one of backends' names (ignored when there are none)
  // Set: an error-severity Diagnostic of this stage (computed, or read back from its cached
  // manifest) means its artifact holds only part of what was asked, e.g. the export formats
  // that passed: the artifact is committed (and reused from the cache like any other), the
  // observer sees the stage finish, and the run then fails with kInfeasible whose message
  // joins those diagnostics, so callers exit 8 on every run of it, not only the first.
  bool error_diagnostics_fail_run = false;
  // Optional: a short JSON summary of a committed artifact of this stage, for `swan stage --json`
  // and the GUI (e.g. the five fields of the structured prompt).
  std::function<Expected<nlohmann::json>(const std::filesystem::path& dir)> describe;

  [[nodiscard]] bool IsAvailable() const { return !backends.empty(); }
  [[nodiscard]] const StageBackend* FindBackend(std::string_view backend) const;
};

// Stages in pipeline order.
class StageRegistry {
 public:
  // Fails (kInvalidArgument) on a duplicate name, an input that is not registered earlier, a
  // schema whose group differs from the name, or a default backend that is not declared.
  Expected<void> Add(StageDefinition stage);

  [[nodiscard]] const std::vector<StageDefinition>& Stages() const { return stages_; }
  [[nodiscard]] const StageDefinition* Find(std::string_view name) const;
  // -1 if unknown.
  [[nodiscard]] int IndexOf(std::string_view name) const;
  // "prompt, video, segment, ..."
  [[nodiscard]] std::string NameList() const;
  // Attaches a backend implemented above core (e.g. the GL studio) to a registered stage;
  // `make_default` makes it the stage's default. kInvalidArgument for an unknown stage or a
  // duplicate backend name.
  Expected<void> AddBackend(std::string_view stage, StageBackend backend, bool make_default);
  // kNotFound naming the known stages when `name` is not registered.
  [[nodiscard]] Expected<const StageDefinition*> Require(std::string_view name) const;

 private:
  std::vector<StageDefinition> stages_;
};

}  // namespace swan::pipeline
