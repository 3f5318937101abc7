#include "ui/stage_list_model.h"

#include <QStringList>

#include "core/pipeline/pipeline.h"
#include "ui/qt_adapter.h"

namespace swan::ui {
namespace {

constexpr int kRefreshDelayMs = 300;

}  // namespace

StageListModel::StageListModel(const ProjectSession* session, QObject* parent)
    : QAbstractListModel(parent),
      session_(session),
      cached_(session->Registry().Stages().size(), false) {
  refresh_timer_.setSingleShot(true);
  refresh_timer_.setInterval(kRefreshDelayMs);
  connect(&refresh_timer_, &QTimer::timeout, this, &StageListModel::RefreshCacheStatus);
  connect(session_, &ProjectSession::projectReplaced, this, &StageListModel::RefreshCacheStatus);
  connect(session_, &ProjectSession::saved, this, &StageListModel::RefreshCacheStatus);
  connect(session_, &ProjectSession::valueChanged, this, &StageListModel::ScheduleRefresh);
  RefreshCacheStatus();
}

// NOLINTNEXTLINE(google-default-arguments): see the header.
int StageListModel::rowCount(const QModelIndex& parent) const {
  if (parent.isValid()) return 0;
  return static_cast<int>(session_->Registry().Stages().size()) + 1;
}

const pipeline::StageDefinition* StageListModel::StageAt(int row) const {
  const auto& stages = session_->Registry().Stages();
  if (row < 1 || row > static_cast<int>(stages.size())) return nullptr;
  return &stages[static_cast<std::size_t>(row - 1)];
}

int StageListModel::RowOf(const QString& name) const {
  if (name == ToQString(kProjectGroup)) return 0;
  const int index = session_->Registry().IndexOf(ToStdString(name));
  return index < 0 ? -1 : index + 1;
}

// NOLINTNEXTLINE(google-default-arguments): see the header.
QVariant StageListModel::data(const QModelIndex& index, int role) const {
  if (!index.isValid() || index.row() < 0 || index.row() >= rowCount()) return {};
  if (index.row() == 0) {
    switch (role) {
      case Qt::DisplayRole:
        return tr("Project");
      case kNameRole:
        return ToQString(kProjectGroup);
      case kDocRole:
      case Qt::ToolTipRole:
        return tr("Prompt, seed and number of drones: the settings every stage reads");
      case kIsProjectRole:
      case kIsAvailableRole:
        return true;
      case kAvailabilityRole:
      case kCacheStatusRole:
        return QString();
      case kSummaryRole: {
        if (!session_->HasProject()) return tr("no project open");
        const auto& settings = session_->CurrentProject()->Settings();
        return tr("%1 drones, seed %2")
            .arg(QString::number(settings.drones), QString::number(settings.seed));
      }
      default:
        return {};
    }
  }
  const pipeline::StageDefinition* stage = StageAt(index.row());
  const QString availability =
      QString::fromLatin1(stage->IsAvailable() ? kAvailableText : kUnavailableText);
  QString cache_status;
  if (session_->HasProject()) {
    cache_status = QString::fromLatin1(
        cached_[static_cast<std::size_t>(index.row() - 1)] ? kCachedText : kNotRunText);
  }
  switch (role) {
    case Qt::DisplayRole:
      return ToQString(stage->title);
    case kNameRole:
      return ToQString(stage->name);
    case kDocRole:
      return ToQString(stage->doc);
    case Qt::ToolTipRole:
      return ToQString(stage->doc) + QStringLiteral("\n(") + availability + QStringLiteral(")");
    case kIsProjectRole:
      return false;
    case kIsAvailableRole:
      return stage->IsAvailable();
    case kAvailabilityRole:
      return availability;
    case kCacheStatusRole:
      return cache_status;
    case kSummaryRole:
      return cache_status.isEmpty() ? availability
                                    : availability + QStringLiteral(" \u00b7 ") + cache_status;
    default:
      return {};
  }
}

QHash<int, QByteArray> StageListModel::roleNames() const {
  QHash<int, QByteArray> names = QAbstractListModel::roleNames();
  names.insert(kNameRole, "name");
  names.insert(kDocRole, "doc");
  names.insert(kIsProjectRole, "isProject");
  names.insert(kIsAvailableRole, "isAvailable");
  names.insert(kAvailabilityRole, "availability");
  names.insert(kCacheStatusRole, "cacheStatus");
  names.insert(kSummaryRole, "summary");
  return names;
}

void StageListModel::RefreshCacheStatus() {
  refresh_timer_.stop();
  std::vector<bool> cached(session_->Registry().Stages().size(), false);
  if (const pipeline::Project* project = session_->CurrentProject()) {
    for (const auto& report : pipeline::CachedStages(session_->Registry(), *project)) {
      const int index = session_->Registry().IndexOf(report.stage);
      if (index >= 0) cached[static_cast<std::size_t>(index)] = true;
    }
  }
  cached_ = std::move(cached);
  // The project entry's summary (drones, seed) may have changed too.
  Q_EMIT dataChanged(index(0), index(rowCount() - 1));
}

void StageListModel::ScheduleRefresh() {
  // The project entry's summary follows edits at once; the cache check waits for a pause.
  Q_EMIT dataChanged(index(0), index(0));
  refresh_timer_.start();
}

}  // namespace swan::ui
