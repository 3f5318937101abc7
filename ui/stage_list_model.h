// The pipeline as a list: row 0 is the project settings entry ("Project"), then every registered
// stage in pipeline order. Generic over the registry, so stages and backends that land later show
// up without changes here.
#pragma once

#include <QAbstractListModel>
#include <QString>
#include <QTimer>
#include <QVariant>
#include <vector>

#include "ui/project_session.h"

namespace swan::ui {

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
  };

  static constexpr const char* kAvailableText = "available";
  static constexpr const char* kUnavailableText = "not in this build yet";
  static constexpr const char* kCachedText = "cached";
  static constexpr const char* kNotRunText = "not run";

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
  void RefreshCacheStatus();

 private:
  void ScheduleRefresh();

  const ProjectSession* session_;
  std::vector<bool> cached_;  // per stage, in registry order
  // Edits change cache keys; checking the cache re-hashes artifacts, so edits in quick
  // succession (typing a prompt) share one refresh.
  QTimer refresh_timer_;
};

}  // namespace swan::ui
