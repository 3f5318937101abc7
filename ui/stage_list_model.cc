#include "ui/stage_list_model.h"

#include <QColor>
#include <QStringList>

#include "core/pipeline/pipeline.h"
#include "ui/pipeline_runner.h"
#include "ui/qt_adapter.h"

namespace swan::ui {
namespace {

constexpr int kRefreshDelayMs = 300;

bool IsCacheState(StageState state) {
  return state == StageState::kCached || state == StageState::kStale ||
         state == StageState::kNotRun;
}

}  // namespace

QString StageStateName(StageState state) {
  switch (state) {
    case StageState::kNotRun:
      return QStringLiteral("not run");
    case StageState::kCached:
      return QStringLiteral("cached");
    case StageState::kStale:
      return QStringLiteral("stale");
    case StageState::kQueued:
      return QStringLiteral("queued");
    case StageState::kRunning:
      return QStringLiteral("running");
    case StageState::kFailed:
      return QStringLiteral("failed");
    case StageState::kCancelled:
      return QStringLiteral("cancelled");
  }
  return QStringLiteral("not run");
}

StageListModel::StageListModel(const ProjectSession* session, QObject* parent)
    : QAbstractListModel(parent),
      session_(session),
      live_(session->Registry().Stages().size()) {
  refresh_timer_.setSingleShot(true);
  refresh_timer_.setInterval(kRefreshDelayMs);
  connect(&refresh_timer_, &QTimer::timeout, this, &StageListModel::RefreshCacheStatus);
  connect(session_, &ProjectSession::projectReplaced, this, &StageListModel::RefreshCacheStatus);
  connect(session_, &ProjectSession::saved, this, &StageListModel::RefreshCacheStatus);
  connect(session_, &ProjectSession::valueChanged, this, &StageListModel::OnValueChanged);
  RefreshCacheStatus();
}

void StageListModel::AttachRunner(const PipelineRunner* runner) {
  runner_ = runner;
  connect(runner, &PipelineRunner::runStarted, this, &StageListModel::OnRunStarted);
  connect(runner, &PipelineRunner::stageStarted, this,
          [this](const QString& stage) { OnStageStarted(stage); });
  connect(runner, &PipelineRunner::stageProgress, this, &StageListModel::OnStageProgress);
  connect(runner, &PipelineRunner::stageFinished, this,
          [this](const QString& stage) { OnStageFinished(stage); });
  connect(runner, &PipelineRunner::runSucceeded, this,
          [this] { OnRunEnded(QString(), StageState::kCached, QString()); });
  connect(runner, &PipelineRunner::runFailed, this,
          [this](const QString& stage, const QString& message) {
            OnRunEnded(stage, StageState::kFailed, message);
          });
  connect(runner, &PipelineRunner::runCancelled, this, [this](const QString& stage) {
    OnRunEnded(stage, StageState::kCancelled, tr("cancelled by the user"));
  });
}

StageState StageListModel::StateOf(const QString& name) const {
  const int index = session_->Registry().IndexOf(ToStdString(name));
  if (index < 0) return StageState::kNotRun;
  return live_[static_cast<std::size_t>(index)].state;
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
  const Live& live = live_[static_cast<std::size_t>(index.row() - 1)];
  QString cache_status;
  if (session_->HasProject()) {
    const StageState cache_state = IsCacheState(live.state) ? live.state : live.before_run;
    cache_status = cache_state == StageState::kCached  ? QString::fromLatin1(kCachedText)
                   : cache_state == StageState::kStale ? QString::fromLatin1(kStaleText)
                                                       : QString::fromLatin1(kNotRunText);
  }
  QString state_text = cache_status;
  switch (live.state) {
    case StageState::kQueued:
      state_text = tr("queued");
      break;
    case StageState::kRunning:
      state_text = tr("running %1%").arg(qRound(100.0 * live.fraction));
      if (!live.message.isEmpty()) state_text += QStringLiteral(" \u00b7 ") + live.message;
      break;
    case StageState::kFailed:
      state_text = tr("failed: %1").arg(live.message);
      break;
    case StageState::kCancelled:
      state_text = tr("cancelled");
      break;
    default:
      break;
  }
  switch (role) {
    case Qt::DisplayRole:
      return ToQString(stage->title);
    case kNameRole:
      return ToQString(stage->name);
    case kDocRole:
      return ToQString(stage->doc);
    case Qt::ToolTipRole: {
      QString tip =
          ToQString(stage->doc) + QStringLiteral("\n(") + availability + QStringLiteral(")");
      if (live.state == StageState::kFailed) tip += QStringLiteral("\n") + live.message;
      return tip;
    }
    case kIsProjectRole:
      return false;
    case kIsAvailableRole:
      return stage->IsAvailable();
    case kAvailabilityRole:
      return availability;
    case kCacheStatusRole:
      return cache_status;
    case kSummaryRole:
      if (!stage->IsAvailable() || state_text.isEmpty()) {
        return state_text.isEmpty() ? availability
                                    : availability + QStringLiteral(" \u00b7 ") + state_text;
      }
      return live.state == StageState::kCached || live.state == StageState::kStale ||
                     live.state == StageState::kNotRun
                 ? availability + QStringLiteral(" \u00b7 ") + state_text
                 : state_text;
    case kStateRole:
      return StageStateName(live.state);
    case kFractionRole:
      return live.fraction;
    case kMessageRole:
      return live.message;
    case Qt::ForegroundRole:
      if (live.state == StageState::kFailed) return QColor(Qt::red);
      return {};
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
  names.insert(kStateRole, "state");
  names.insert(kFractionRole, "fraction");
  names.insert(kMessageRole, "message");
  return names;
}

void StageListModel::RefreshCacheStatus() {
  refresh_timer_.stop();
  if (runner_ && runner_->IsRunning()) return;
  std::vector<bool> cached(session_->Registry().Stages().size(), false);
  cached_reports_.clear();
  if (const pipeline::Project* project = session_->CurrentProject()) {
    cached_reports_ = pipeline::CachedStages(session_->Registry(), *project);
    for (const auto& report : cached_reports_) {
      const int index = session_->Registry().IndexOf(report.stage);
      if (index >= 0) cached[static_cast<std::size_t>(index)] = true;
    }
  }
  for (std::size_t i = 0; i < live_.size(); ++i) {
    Live& live = live_[i];
    if (cached[i]) {
      live = Live{StageState::kCached, StageState::kCached, 0.0, QString()};
    } else if (live.state == StageState::kCached) {
      live.state = StageState::kStale;
    }
  }
  // The project entry's summary (drones, seed) may have changed too.
  Q_EMIT dataChanged(index(0), index(rowCount() - 1));
}

void StageListModel::OnValueChanged(const QString& dotted_name) {
  const QString group = dotted_name.section(QLatin1Char('.'), 0, 0);
  if (group == ToQString(kProjectGroup)) {
    MarkStaleFrom(0);
  } else {
    const int stage = session_->Registry().IndexOf(ToStdString(group));
    if (stage >= 0) MarkStaleFrom(stage);
  }
  // The project entry's summary follows edits at once; the cache check waits for a pause.
  Q_EMIT dataChanged(index(0), index(0));
  refresh_timer_.start();
}

void StageListModel::MarkStaleFrom(int stage_index) {
  for (std::size_t i = static_cast<std::size_t>(stage_index); i < live_.size(); ++i) {
    Live& live = live_[i];
    if (live.state == StageState::kCached) live.state = StageState::kStale;
    if (live.before_run == StageState::kCached) live.before_run = StageState::kStale;
  }
  Q_EMIT dataChanged(index(stage_index + 1), index(rowCount() - 1));
}

void StageListModel::OnRunStarted(int /*first*/, int last) {
  refresh_timer_.stop();
  for (int i = 0; i < static_cast<int>(live_.size()); ++i) {
    Live& live = live_[static_cast<std::size_t>(i)];
    const StageState settled = IsCacheState(live.state) ? live.state : live.before_run;
    live.before_run = settled;
    live.fraction = 0.0;
    live.message.clear();
    // Stages before `first` come from the cache; stages in range may too, which their
    // stageFinished says. Until then every stage up to `last` waits.
    live.state = i <= last && session_->Registry().Stages()[static_cast<std::size_t>(i)]
                                  .IsAvailable()
                     ? StageState::kQueued
                     : settled;
  }
  Q_EMIT dataChanged(index(1), index(rowCount() - 1));
}

void StageListModel::OnStageStarted(const QString& stage) {
  const int i = session_->Registry().IndexOf(ToStdString(stage));
  if (i < 0) return;
  live_[static_cast<std::size_t>(i)].state = StageState::kRunning;
  live_[static_cast<std::size_t>(i)].fraction = 0.0;
  live_[static_cast<std::size_t>(i)].message.clear();
  EmitStageChanged(i);
}

void StageListModel::OnStageProgress(const QString& stage, double fraction,
                                     const QString& message) {
  const int i = session_->Registry().IndexOf(ToStdString(stage));
  if (i < 0) return;
  Live& live = live_[static_cast<std::size_t>(i)];
  live.state = StageState::kRunning;
  live.fraction = fraction;
  live.message = message;
  EmitStageChanged(i);
}

void StageListModel::OnStageFinished(const QString& stage) {
  const int i = session_->Registry().IndexOf(ToStdString(stage));
  if (i < 0) return;
  live_[static_cast<std::size_t>(i)] =
      Live{StageState::kCached, StageState::kCached, 1.0, QString()};
  EmitStageChanged(i);
}

void StageListModel::OnRunEnded(const QString& stage, StageState state, const QString& message) {
  for (std::size_t i = 0; i < live_.size(); ++i) {
    Live& live = live_[i];
    const bool is_stage =
        !stage.isEmpty() && session_->Registry().Stages()[i].name == ToStdString(stage);
    if (is_stage && state != StageState::kCached) {
      live.state = state;
      live.message = message;
    } else if (live.state == StageState::kQueued || live.state == StageState::kRunning) {
      live.state = live.before_run;
    }
  }
  if (stage.isEmpty() && state == StageState::kFailed) {
    // The run failed before any stage started (e.g. an imported file is missing): say so on the
    // first stage that was waiting.
    for (Live& live : live_) {
      if (live.state != StageState::kCached) {
        live.state = StageState::kFailed;
        live.message = message;
        break;
      }
    }
  }
  Q_EMIT dataChanged(index(1), index(rowCount() - 1));
}

void StageListModel::EmitStageChanged(int stage_index) {
  Q_EMIT dataChanged(index(stage_index + 1), index(stage_index + 1));
}

}  // namespace swan::ui
