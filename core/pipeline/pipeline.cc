#include "core/pipeline/pipeline.h"

#include <algorithm>
#include <chrono>
#include <mutex>

#include "core/common/hash.h"
#include "core/pipeline/artifact_store.h"

namespace swan::pipeline {
namespace {

class ObserverLogSink final : public LogSink {
 public:
  ObserverLogSink(PipelineObserver& observer, std::mutex& mutex)
      : observer_(observer), mutex_(mutex) {}
  void Log(LogLevel level, std::string_view message) override {
    const std::lock_guard lock(mutex_);
    observer_.OnLog(level, message);
  }

 private:
  PipelineObserver& observer_;
  std::mutex& mutex_;
};

// Inputs of `stage` from the artifacts produced so far (all inputs precede it in the registry).
std::vector<StageInput> InputsOf(const StageDefinition& stage,
                                 const std::vector<StageReport>& done) {
  std::vector<StageInput> inputs;
  for (const auto& name : stage.inputs) {
    for (const auto& report : done) {
      if (report.stage == name) inputs.push_back({name, report.dir, report.content_hash});
    }
  }
  return inputs;
}

// A computed stage: its committed report, or (nothing committed) its request to retry upstream.
struct Computed {
  StageReport report;
  std::optional<UpstreamRetry> retry;
};

Expected<Computed> ComputeStage(const StageDefinition& stage, const StageSettings& settings,
                                const Project& project, std::vector<StageInput> inputs,
                                const std::string& key, const ArtifactStore& store,
                                PipelineObserver& observer, std::mutex& mutex,
                                const CancelToken& cancel) {
  const StageBackend* backend = stage.FindBackend(settings.backend);
  if (!backend) {
    return MakeError(ErrorCode::kInvalidParams,
                     stage.name + ".backend = \"" + settings.backend + "\" is not available");
  }
  auto temp = store.BeginWrite(stage.name, key);
  if (!temp) return tl::unexpected<Error>(temp.error());

  ObserverLogSink log(observer, mutex);
  StageContext context;
  context.inputs = std::move(inputs);
  context.params = settings.params;
  context.project = project.Settings();
  context.output_dir = *temp;
  context.project_dir = project.Dir();
  context.log = &log;
  context.progress = Progress(
      [&observer, &mutex, &stage](double fraction, std::string_view message) {
        const std::lock_guard lock(mutex);
        observer.OnProgress(stage, fraction, message);
      },
      cancel);

  const auto start = std::chrono::steady_clock::now();
  Expected<StageOutcome> outcome = MakeError(ErrorCode::kInternal, "stage did not run");
  try {
    outcome = backend->run(context);
  } catch (const std::exception& e) {
    outcome = MakeError(ErrorCode::kInternal,
                        std::string("unexpected exception (a bug; please report it): ") + e.what());
  }
  const double seconds =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  if (!outcome || cancel.IsCancelled()) {
    store.Abandon(*temp);
    if (cancel.IsCancelled()) return MakeError(ErrorCode::kCancelled, "cancelled by the user");
    return tl::unexpected<Error>(outcome.error().WithContext("stage '" + stage.name + "'"));
  }
  if (outcome->retry) {
    store.Abandon(*temp);
    Computed computed;
    computed.report.stage = stage.name;
    computed.report.diagnostics = outcome->diagnostics;
    computed.retry = outcome->retry;
    return computed;
  }
  auto manifest =
      store.Commit(*temp, stage.name, key, backend->name, outcome->diagnostics, seconds);
  if (!manifest) {
    store.Abandon(*temp);
    return tl::unexpected<Error>(manifest.error());
  }
  StageReport report;
  report.stage = stage.name;
  report.status = StageStatus::kComputed;
  report.backend = backend->name;
  report.key = key;
  report.dir = store.DirFor(stage.name, key);
  report.content_hash = manifest->content_hash;
  report.seconds = seconds;
  report.diagnostics = outcome->diagnostics;
  return Computed{std::move(report), std::nullopt};
}

// Whether `upstream` is `stage` or one of its transitive inputs.
bool DependsOn(const StageRegistry& registry, const StageDefinition& stage,
               const std::string& upstream) {
  for (const auto& input : stage.inputs) {
    if (input == upstream) return true;
    const StageDefinition* def = registry.Find(input);
    if (def && DependsOn(registry, *def, upstream)) return true;
  }
  return false;
}

Expected<std::string> ExternalFingerprint(const StageDefinition& stage,
                                          const StageSettings& settings, const Project& project) {
  const StageBackend* backend = stage.FindBackend(settings.backend);
  if (!backend || !backend->fingerprint) return std::string();
  auto fingerprint = backend->fingerprint(settings.params, project.Dir());
  if (!fingerprint) {
    return tl::unexpected<Error>(fingerprint.error().WithContext("stage '" + stage.name + "'"));
  }
  return fingerprint;
}

// The run's error when `stage` fails runs on error diagnostics and `report` has some.
std::optional<Error> FailureOf(const StageDefinition& stage, const StageReport& report) {
  if (!stage.error_diagnostics_fail_run) return std::nullopt;
  std::string message;
  for (const Diagnostic& d : report.diagnostics) {
    if (d.severity != Severity::kError) continue;
    message += (message.empty() ? "" : "; ") + d.message;
  }
  if (message.empty()) return std::nullopt;
  return Error{ErrorCode::kInfeasible, "stage '" + stage.name + "': " + message};
}

StageReport CacheHit(const StageDefinition& stage, const ArtifactManifest& manifest,
                     const ArtifactStore& store) {
  StageReport report;
  report.stage = stage.name;
  report.status = StageStatus::kCacheHit;
  report.backend = manifest.backend;
  report.key = manifest.key;
  report.dir = store.DirFor(stage.name, manifest.key);
  report.content_hash = manifest.content_hash;
  report.seconds = manifest.compute_seconds;
  report.diagnostics = manifest.diagnostics;
  return report;
}

}  // namespace

std::string_view StageStatusName(StageStatus status) {
  switch (status) {
    case StageStatus::kComputed:
      return "computed";
    case StageStatus::kCacheHit:
      return "cached";
    case StageStatus::kUnavailable:
      return "unavailable";
  }
  return "unavailable";
}

std::string StageKey(const StageDefinition& stage, const StageSettings& settings,
                     const ProjectSettings& project, const std::vector<StageInput>& inputs,
                     const std::string& external) {
  const StageBackend* backend = stage.FindBackend(settings.backend);
  nlohmann::json in = nlohmann::json::array();
  for (const auto& input : inputs) in.push_back({input.stage, input.content_hash});
  // nlohmann::json keeps object keys sorted, so dump() is canonical.
  const nlohmann::json material = {{"stage", stage.name},
                                   {"backend", settings.backend},
                                   {"backend_version", backend ? backend->version : 0},
                                   {"params", settings.params},
                                   {"project", ProjectSettingsTable().ToJson(project)},
                                   {"inputs", in},
                                   {"external", external}};
  return HashText(material.dump());
}

Expected<RunSummary> RunPipeline(const StageRegistry& registry, const Project& project,
                                 const RunRequest& request, PipelineObserver& observer,
                                 const CancelToken& cancel) {
  const auto& stages = registry.Stages();
  int first = 0;
  int last = static_cast<int>(stages.size()) - 1;
  if (!request.from.empty()) {
    auto stage = registry.Require(request.from);
    if (!stage) return tl::unexpected<Error>(stage.error());
    first = registry.IndexOf(request.from);
    if (!(*stage)->IsAvailable()) {
      return MakeError(ErrorCode::kUnavailable, "stage '" + (*stage)->name + "' (" +
                                                    (*stage)->title +
                                                    ") has no backend in this build, so it "
                                                    "cannot run");
    }
  }
  if (!request.to.empty()) {
    auto stage = registry.Require(request.to);
    if (!stage) return tl::unexpected<Error>(stage.error());
    last = registry.IndexOf(request.to);
  }
  if (first > last) {
    return MakeError(ErrorCode::kInvalidArgument, "--from " + request.from + " comes after --to " +
                                                      request.to +
                                                      "; the order is: " + registry.NameList());
  }

  const ArtifactStore store(project.CacheDir());
  std::error_code ec;
  std::filesystem::create_directories(store.CacheDir(), ec);
  if (ec) {
    return MakeError(ErrorCode::kIo, "cannot create the cache folder '" +
                                         store.CacheDir().string() + "': " + ec.message());
  }
  if (const int removed = store.CleanStale(); removed > 0) {
    observer.OnLog(LogLevel::kInfo, "removed " + std::to_string(removed) +
                                        " unfinished artifact(s) left by an interrupted run");
  }

  std::mutex mutex;
  RunSummary summary;
  Project working = project;  // carries the parameters changed by UpstreamRetry requests
  for (int i = 0; i <= last; ++i) {
    const StageDefinition& stage = stages[static_cast<std::size_t>(i)];
    const bool in_range = i >= first;
    if (cancel.IsCancelled()) return MakeError(ErrorCode::kCancelled, "cancelled by the user");
    if (!stage.IsAvailable()) {
      if (!in_range) {
        return MakeError(ErrorCode::kUnavailable,
                         "stage '" + stage.name + "' (" + stage.title +
                             ") has no backend in this build, and stage '" + request.from +
                             "' needs its output");
      }
      for (int j = i; j <= last; ++j) {
        const StageDefinition& missing = stages[static_cast<std::size_t>(j)];
        if (missing.IsAvailable()) continue;
        summary.unavailable.push_back(missing.name);
      }
      StageReport report;
      report.stage = stage.name;
      report.status = StageStatus::kUnavailable;
      observer.OnStageFinished(report);
      summary.stages.push_back(std::move(report));
      break;
    }

    const StageSettings& settings = working.Stage(stage.name);
    std::vector<StageInput> inputs = InputsOf(stage, summary.stages);
    auto external = ExternalFingerprint(stage, settings, working);
    if (!external) return tl::unexpected<Error>(external.error());
    const std::string key = StageKey(stage, settings, working.Settings(), inputs, *external);
    const bool recompute = in_range && (request.force || !request.from.empty());

    bool replaced_corrupt = false;
    if (!recompute) {
      auto cached = store.Verify(stage.name, key);
      if (cached) {
        StageReport report = CacheHit(stage, *cached, store);
        observer.OnStageFinished(report);
        if (auto failure = FailureOf(stage, report)) return tl::unexpected<Error>(*failure);
        summary.stages.push_back(std::move(report));
        continue;
      }
      if (cached.error().code == ErrorCode::kCorruptData) {
        replaced_corrupt = true;
        observer.OnLog(LogLevel::kWarning, cached.error().message + "; recomputing it");
      }
      if (!in_range) {
        return MakeError(ErrorCode::kNotFound,
                         "stage '" + stage.name +
                             "' has no cached output for the current "
                             "settings, and --from " +
                             request.from +
                             " does not compute earlier stages; run `swan run --to " + stage.name +
                             "` first, or drop --from");
      }
    }

    observer.OnStageStarted(stage, i, last + 1);
    auto computed = ComputeStage(stage, settings, working, std::move(inputs), key, store, observer,
                                 mutex, cancel);
    if (!computed) return tl::unexpected<Error>(computed.error());
    if (computed->retry) {
      const UpstreamRetry& retry = *computed->retry;
      const StageDefinition* target = registry.Find(retry.stage);
      if (!target || retry.stage == stage.name || !DependsOn(registry, stage, retry.stage)) {
        return MakeError(ErrorCode::kInternal, "stage '" + stage.name + "' asked to retry '" +
                                                   retry.stage +
                                                   "', which is not one of its inputs (a bug)");
      }
      if (static_cast<int>(summary.adjustments.size()) >= request.max_retries) {
        return MakeError(ErrorCode::kInfeasible,
                         "stage '" + stage.name + "' still asks to re-run '" + retry.stage +
                             "' after " + std::to_string(request.max_retries) +
                             " retries: " + retry.reason);
      }
      if (auto ok = working.Set(retry.stage + "." + retry.param, retry.value); !ok) {
        return tl::unexpected<Error>(ok.error().WithContext(
            "stage '" + stage.name + "' asked to set " + retry.stage + "." + retry.param));
      }
      observer.OnLog(LogLevel::kInfo, "stage '" + stage.name + "': " + retry.reason +
                                          "; re-running from '" + retry.stage + "' with " +
                                          retry.stage + "." + retry.param + " = " +
                                          retry.value.dump());
      summary.adjustments.push_back(retry);
      const int restart = registry.IndexOf(retry.stage);
      std::erase_if(summary.stages,
                    [&](const StageReport& r) { return registry.IndexOf(r.stage) >= restart; });
      first = std::min(first, restart);
      i = restart - 1;
      continue;
    }
    StageReport& report = computed->report;
    report.replaced_corrupt = replaced_corrupt;
    if (replaced_corrupt) {
      report.diagnostics.push_back(
          Diagnostic{Severity::kWarning, "cache.corrupt", std::nullopt, std::nullopt,
                     "the cached artifact was corrupt and was recomputed"});
    }
    observer.OnStageFinished(report);
    if (auto failure = FailureOf(stage, report)) return tl::unexpected<Error>(*failure);
    summary.stages.push_back(std::move(report));
  }
  return summary;
}

std::vector<StageReport> CachedStages(const StageRegistry& registry, const Project& project) {
  const ArtifactStore store(project.CacheDir());
  std::vector<StageReport> out;
  for (const auto& stage : registry.Stages()) {
    if (!stage.IsAvailable()) break;
    const StageSettings& settings = project.Stage(stage.name);
    auto external = ExternalFingerprint(stage, settings, project);
    if (!external) break;
    const std::string key =
        StageKey(stage, settings, project.Settings(), InputsOf(stage, out), *external);
    auto cached = store.Verify(stage.name, key);
    if (!cached) break;
    out.push_back(CacheHit(stage, *cached, store));
  }
  return out;
}

}  // namespace swan::pipeline
