#include "ui/pipeline_runner.h"

#include <QMetaObject>
#include <utility>

#include "ui/qt_adapter.h"

namespace swan::ui {

// Runs on the worker thread: turns pipeline events into queued calls on the runner's thread.
class PipelineRunner::Observer final : public pipeline::PipelineObserver {
 public:
  explicit Observer(PipelineRunner* runner) : runner_(runner) {}

  void OnStageStarted(const pipeline::StageDefinition& stage, int index, int count) override {
    running_stage_ = stage.name;
    const QString name = ToQString(stage.name);
    QMetaObject::invokeMethod(
        runner_,
        [runner = runner_, name, index, count] {
          runner->running_stage_name_ = name;
          Q_EMIT runner->stageStarted(name, index, count);
        },
        Qt::QueuedConnection);
  }

  void OnProgress(const pipeline::StageDefinition& stage, double fraction,
                  std::string_view message) override {
    runner_->PostProgress(stage.name, fraction, message);
  }

  void OnStageFinished(const pipeline::StageReport& report) override {
    running_stage_.clear();
    QMetaObject::invokeMethod(
        runner_,
        [runner = runner_, report] {
          runner->running_stage_name_.clear();
          runner->last_reports_.push_back(report);
          Q_EMIT runner->stageFinished(ToQString(report.stage),
                                       ToQString(pipeline::StageStatusName(report.status)),
                                       PathToQString(report.dir));
        },
        Qt::QueuedConnection);
  }

  void OnLog(LogLevel /*level*/, std::string_view message) override {
    const QString text = ToQString(message);
    QMetaObject::invokeMethod(
        runner_, [runner = runner_, text] { Q_EMIT runner->logMessage(text); },
        Qt::QueuedConnection);
  }

  [[nodiscard]] const std::string& RunningStage() const { return running_stage_; }

 private:
  PipelineRunner* runner_;
  std::string running_stage_;
};

PipelineRunner::PipelineRunner(QObject* parent) : QObject(parent) {}

PipelineRunner::~PipelineRunner() {
  cancel_.Cancel();
  JoinWorker();
}

bool PipelineRunner::Start(const pipeline::StageRegistry& registry,
                           const pipeline::Project& project, const pipeline::RunRequest& request) {
  if (running_) return false;
  JoinWorker();
  running_ = true;
  cancel_ = CancelToken();
  cancel_requested_.reset();
  last_summary_.reset();
  last_reports_.clear();
  running_stage_name_.clear();
  {
    const std::lock_guard lock(progress_mutex_);
    pending_progress_.reset();
    progress_posted_ = false;
  }
  const int last_index = static_cast<int>(registry.Stages().size()) - 1;
  const int first = request.from.empty() ? 0 : registry.IndexOf(request.from);
  const int last = request.to.empty() ? last_index : registry.IndexOf(request.to);
  Q_EMIT runStarted(first, last);

  worker_ = std::thread([this, &registry, project, request, token = cancel_] {
    Observer observer(this);
    Expected<pipeline::RunSummary> result =
        pipeline::RunPipeline(registry, project, request, observer, token);
    const std::string running_stage = observer.RunningStage();
    QMetaObject::invokeMethod(
        this,
        [this, result = std::move(result), running_stage]() mutable {
          Finish(std::move(result), running_stage);
        },
        Qt::QueuedConnection);
  });
  return true;
}

void PipelineRunner::Cancel() {
  if (!running_ || cancel_.IsCancelled()) return;
  cancel_requested_ = std::chrono::steady_clock::now();
  cancel_.Cancel();
}

void PipelineRunner::WaitForWorker() { JoinWorker(); }

void PipelineRunner::JoinWorker() {
  if (worker_.joinable()) worker_.join();
}

void PipelineRunner::PostProgress(const std::string& stage, double fraction,
                                  std::string_view message) {
  const std::lock_guard lock(progress_mutex_);
  pending_progress_ = PendingProgress{stage, fraction, std::string(message)};
  if (progress_posted_) return;
  progress_posted_ = true;
  QMetaObject::invokeMethod(this, [this] { FlushProgress(); }, Qt::QueuedConnection);
}

void PipelineRunner::FlushProgress() {
  std::optional<PendingProgress> progress;
  {
    const std::lock_guard lock(progress_mutex_);
    progress = std::move(pending_progress_);
    pending_progress_.reset();
    progress_posted_ = false;
  }
  if (!progress) return;
  const QString stage = ToQString(progress->stage);
  // A report that overtook its stage's start or trailed its end says nothing current.
  if (stage != running_stage_name_) return;
  Q_EMIT stageProgress(stage, progress->fraction, ToQString(progress->message));
}

void PipelineRunner::Finish(Expected<pipeline::RunSummary> result,
                            const std::string& running_stage) {
  JoinWorker();
  running_ = false;
  running_stage_name_.clear();
  if (result) {
    last_summary_ = std::move(*result);
    Q_EMIT runSucceeded();
    return;
  }
  const QString stage = ToQString(running_stage);
  if (result.error().code == ErrorCode::kCancelled) {
    if (cancel_requested_) {
      last_cancel_latency_s_ =
          std::chrono::duration<double>(std::chrono::steady_clock::now() - *cancel_requested_)
              .count();
    }
    Q_EMIT runCancelled(stage);
    return;
  }
  Q_EMIT runFailed(stage, ErrorText(result.error()));
}

}  // namespace swan::ui
