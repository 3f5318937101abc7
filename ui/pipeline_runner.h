// The window's adapter over core/pipeline's RunPipeline (DESIGN.md §10): it runs a request on a
// worker thread over a copy of the project and reports what happens as Qt signals, which reach
// the receivers on the runner's own (GUI) thread as queued events. The core knows no Qt; this
// class is the only bridge.
//
// Order of signals for one run: runStarted, then per stage either stageFinished (a cache hit) or
// stageStarted, any number of stageProgress, stageFinished; finally exactly one of runSucceeded,
// runFailed or runCancelled. IsRunning() is true from Start until that last signal is emitted.
//
// Progress: stages may report thousands of fractions per second from several threads; the
// adapter keeps only the latest one and posts at most one pending progress event at a time, so
// the GUI's event queue never floods.
//
// Cancel() sets the core CancelToken; the stage polls it at its safe points, the pipeline
// discards what the stage was writing (artifacts are committed atomically), and runCancelled
// follows. Artifacts of stages that finished earlier stay committed.
#pragma once

#include <QObject>
#include <QString>
#include <atomic>
#include <chrono>
#include <memory>
#include <mutex>
#include <optional>
#include <string>
#include <thread>
#include <vector>

#include "core/common/progress.h"
#include "core/pipeline/pipeline.h"
#include "core/pipeline/project.h"
#include "core/pipeline/stage.h"

namespace swan::ui {

class PipelineRunner : public QObject {
  Q_OBJECT

 public:
  explicit PipelineRunner(QObject* parent = nullptr);
  // Cancels a run in progress and waits for the worker thread.
  ~PipelineRunner() override;

  PipelineRunner(const PipelineRunner&) = delete;
  PipelineRunner& operator=(const PipelineRunner&) = delete;

  // Starts `request` over a copy of `project` (edits made meanwhile do not affect the run).
  // `registry` must outlive the run. Returns false, starting nothing, while a run is in progress.
  bool Start(const pipeline::StageRegistry& registry, const pipeline::Project& project,
             const pipeline::RunRequest& request);
  // Asks the running stage to stop (no effect when idle).
  void Cancel();
  [[nodiscard]] bool IsRunning() const { return running_; }
  // Blocks until the worker thread of the current run has returned (tests, shutdown). Signals
  // of that run are still delivered through the event loop afterwards.
  void WaitForWorker();

  // The summary of the last successful run; std::nullopt before one, or after a failure.
  [[nodiscard]] const std::optional<pipeline::RunSummary>& LastSummary() const {
    return last_summary_;
  }
  // Reports of the stages the last run finished (also for a failed or cancelled run: the stages
  // before the failing one), in pipeline order.
  [[nodiscard]] const std::vector<pipeline::StageReport>& LastReports() const {
    return last_reports_;
  }
  // Seconds from Cancel() to runCancelled of the last cancelled run (negative when none).
  [[nodiscard]] double LastCancelLatencyS() const { return last_cancel_latency_s_; }

 Q_SIGNALS:
  // `first` and `last`: indices into the registry of the requested range.
  void runStarted(int first, int last);
  void stageStarted(const QString& stage, int index, int count);
  void stageProgress(const QString& stage, double fraction, const QString& message);
  // `status`: "computed" or "cached" (StageStatusName); `dir`: the artifact folder.
  void stageFinished(const QString& stage, const QString& status, const QString& dir);
  void logMessage(const QString& message);
  void runSucceeded();
  // `stage`: the stage that was running (empty when the run failed before any stage started).
  void runFailed(const QString& stage, const QString& message);
  void runCancelled(const QString& stage);

 private:
  class Observer;
  struct PendingProgress {
    std::string stage;
    double fraction = 0.0;
    std::string message;
  };

  void PostProgress(const std::string& stage, double fraction, std::string_view message);
  void FlushProgress();
  void Finish(Expected<pipeline::RunSummary> result, const std::string& running_stage);
  void JoinWorker();

  std::thread worker_;
  bool running_ = false;
  CancelToken cancel_;
  std::optional<std::chrono::steady_clock::time_point> cancel_requested_;
  std::optional<pipeline::RunSummary> last_summary_;
  std::vector<pipeline::StageReport> last_reports_;
  double last_cancel_latency_s_ = -1.0;
  // The stage running now as the GUI thread has heard it (empty between stages).
  QString running_stage_name_;

  std::mutex progress_mutex_;
  std::optional<PendingProgress> pending_progress_;
  bool progress_posted_ = false;
};

}  // namespace swan::ui
