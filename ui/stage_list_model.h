// The pipeline as a list: row 0 is the project settings entry ("Project"), then every registered
// stage in pipeline order. Generic over the registry, so stages and backends that land later show
// up without changes here.
//
// Each stage has a live state (StageState): what the cache holds for the current settings
// (cached / stale / not run) and, while a PipelineRunner runs, queued / running (with its
// progress fraction and message) / failed (with the diagnostic's text) / cancelled. An edit of a
// parameter of group G marks G and every stage after it stale at once (an edit of the project
// group marks every stage); a debounced check of the cache follows. Attach a runner with
// AttachRunner to follow its runs.
#pragma once

#include <QAbstractListModel>
#include <QString>
#include <QTimer>
#include <QVariant>
#include <vector>

#include "core/pipeline/pipeline.h"
#include "ui/project_session.h"

namespace swan::ui {

class PipelineRunner;

enum class StageState {
  kNotRun,     // nothing cached for the current settings, and nothing ever was this session
  kCached,     // a verified artifact for the current settings
  kStale,      // it was cached, and an edit since changed its inputs or parameters
  kQueued,     // in the range of the run in progress, not started yet
  kRunning,    // computing now
  kFailed,     // the last run failed in this stage
  kCancelled,  // the last run was cancelled in this stage
};

// "not run", "cached", "stale", "queued", "running", "failed", "cancelled".
QString StageStateName(StageState state);

class StageListModel : public QAbstractListModel {
  Q_OBJECT

 public:
  enum Role {
    kNameRole = Qt::UserRole + 1,  // QString: "project", "prompt", "video", ...
    kDocRole,                      // QString: the stage's one-sentence doc
    kIsProjectRole,                // bool: the project settings entry (row 0)
    kIsAvailableRole,              // bool: the stage has a backend in this build
    kAvailabilityRole,             // QString: "available" or "not in this build yet"
    kCacheStatusRole,              // QString: "cached" / "not run"; empty without a project
    kSummaryRole,                  // QString: the second line the stage list shows
    kStateRole,                    // QString: StageStateName of the stage's live state
    kFractionRole,                 // double: progress of a running stage in [0, 1]
    kMessageRole,                  // QString: progress message, or the failure's text
  };

  static constexpr const char* kAvailableText = "available";
  static constexpr const char* kUnavailableText = "not in this build yet";
  static constexpr const char* kCachedText = "cached";
  static constexpr const char* kNotRunText = "not run";
  static constexpr const char* kStaleText = "stale";

  // `session` must outlive the model.
  explicit StageListModel(const ProjectSession* session, QObject* parent = nullptr);

  // The defaults repeat QAbstractItemModel's, so calls through either type agree.
  // NOLINTNEXTLINE(google-default-arguments)
  [[nodiscard]] int rowCount(const QModelIndex& parent = QModelIndex()) const override;
  // NOLINTNEXTLINE(google-default-arguments)
  [[nodiscard]] QVariant data(const QModelIndex& index, int role = Qt::DisplayRole) const override;
  [[nodiscard]] QHash<int, QByteArray> roleNames() const override;

  // The row of the entry named `name` ("project" or a stage); -1 if unknown.
  [[nodiscard]] int RowOf(const QString& name) const;
  // The stage of `row`; nullptr for the project entry or an invalid row.
  [[nodiscard]] const pipeline::StageDefinition* StageAt(int row) const;

  // Recomputes the cache status of every stage now (reads the cache's manifests and checksums).
  // Does nothing while an attached runner runs (the run's events say more, and hashing large
  // artifacts on the GUI thread would stall it).
  void RefreshCacheStatus();

  // Follows the runs of `runner` (which must outlive the model).
  void AttachRunner(const PipelineRunner* runner);

  // The verified cached artifacts found by the last RefreshCacheStatus, in pipeline order (what
  // pipeline::CachedStages returned), so views need not hash the cache again.
  [[nodiscard]] const std::vector<pipeline::StageReport>& CachedReports() const {
    return cached_reports_;
  }

  // The live state of stage `name`; kNotRun for an unknown name.
  [[nodiscard]] StageState StateOf(const QString& name) const;

 private:
  struct Live {
    StageState state = StageState::kNotRun;
    // The state to return to when a run ends without reaching a queued stage.
    StageState before_run = StageState::kNotRun;
    double fraction = 0.0;
    QString message;
  };

  void OnValueChanged(const QString& dotted_name);
  void MarkStaleFrom(int stage_index);
  void OnRunStarted(int first, int last);
  void OnStageStarted(const QString& stage);
  void OnStageProgress(const QString& stage, double fraction, const QString& message);
  void OnStageFinished(const QString& stage);
  void OnRunEnded(const QString& stage, StageState state, const QString& message);
  void EmitStageChanged(int stage_index);

  const ProjectSession* session_;
  const PipelineRunner* runner_ = nullptr;
  std::vector<Live> live_;  // per stage, in registry order
  std::vector<pipeline::StageReport> cached_reports_;
  // Edits change cache keys; checking the cache re-hashes artifacts, so edits in quick
  // succession (typing a prompt) share one refresh.
  QTimer refresh_timer_;
};

}  // namespace swan::ui
