#include "ui/main_window.h"

#include <QAction>
#include <QApplication>
#include <QCloseEvent>
#include <QComboBox>
#include <QDir>
#include <QDockWidget>
#include <QFileDialog>
#include <QHBoxLayout>
#include <QItemSelectionModel>
#include <QKeySequence>
#include <QLabel>
#include <QListView>
#include <QListWidget>
#include <QMenu>
#include <QMenuBar>
#include <QMessageBox>
#include <QPlainTextEdit>
#include <QPushButton>
#include <QScrollArea>
#include <QSettings>
#include <QShortcut>
#include <QSplitter>
#include <QStatusBar>
#include <QTabWidget>
#include <QToolButton>
#include <QVBoxLayout>
#include <algorithm>
#include <cmath>
#include <utility>

#include "render/camera.h"
#include "ui/param_form.h"
#include "ui/pipeline_runner.h"
#include "ui/project_session.h"
#include "ui/prompt_panel.h"
#include "ui/qt_adapter.h"
#include "ui/show_timeline.h"
#include "ui/show_view.h"
#include "ui/source_video_view.h"
#include "ui/stage_item_delegate.h"
#include "ui/stage_list_model.h"
#include "ui/stage_page.h"
#include "ui/startup.h"
#include "ui/timeline_widget.h"

namespace swan::ui {
namespace {

constexpr int kDefaultWidth = 1400;
constexpr int kDefaultHeight = 860;
constexpr int kLeftDockWidth = 340;
constexpr int kParamsDockWidth = 300;
constexpr int kStatusMessageMs = 5000;
constexpr int kMaxLogLines = 2000;
// Stages whose diagnostics carry video time (they work on the clip); later ones carry show time.
constexpr const char* kVideoTimeStages[] = {"prompt", "video", "segment", "track"};

// Role of a warning item: its show time (double), or invalid when it has none.
constexpr int kWarningTimeRole = Qt::UserRole + 1;

// Keys of the window's settings.
constexpr const char* kGeometryKey = "window/geometry";
constexpr const char* kStateKey = "window/state";
constexpr const char* kLeftSplitterKey = "window/left_splitter";
constexpr const char* kCentreSplitterKey = "window/centre_splitter";
constexpr const char* kViewSplitterKey = "window/view_splitter";
constexpr const char* kInfoSplitterKey = "window/info_splitter";
constexpr const char* kCameraKey = "view/camera";
constexpr const char* kTrailsKey = "view/trails";
constexpr const char* kAllocationKey = "view/allocation";
constexpr const char* kSpeedKey = "view/speed";
constexpr const char* kLoopKey = "view/loop";
// Trails drawn with the View menu's option (seconds).
constexpr double kTrailSeconds = 1.5;

bool IsVideoTimeStage(const std::string& stage) {
  for (const char* name : kVideoTimeStages) {
    if (stage == name) return true;
  }
  return false;
}

// The show time at which the formation shows video time `video_time_s` (the inverse of
// SourceVideoTimeAt over the formation).
double ShowTimeOfVideoTime(const ShowPhases& phases, double video_time_s, double clip_s) {
  if (!phases.HasFormation() || !(clip_s > 0.0)) return video_time_s;
  if (!phases.time_map.empty() && phases.video_fps > 0.0) {
    return TimeMapShowTimeOf(phases.time_map, video_time_s * phases.video_fps);
  }
  const double u = std::clamp(video_time_s / clip_s, 0.0, 1.0);
  return phases.formation_begin_s + u * (phases.formation_end_s - phases.formation_begin_s);
}

QString FormatExtreme(const Extreme& e, const QString& unit) {
  QString text =
      std::isfinite(e.value) ? QString::number(e.value, 'f', 3) + unit : QStringLiteral("\u2013");
  if (e.drone >= 0) {
    text += e.other_drone >= 0
                ? QStringLiteral(" (drones %1\u2013%2").arg(e.drone).arg(e.other_drone)
                : QStringLiteral(" (drone %1").arg(e.drone);
    text += QStringLiteral(", t = %1 s)").arg(e.time_s, 0, 'f', 2);
  }
  return text;
}

}  // namespace

MainWindow::MainWindow(ProjectSession* session, QWidget* parent)
    : QMainWindow(parent), session_(session) {
  setObjectName(QStringLiteral("main_window"));
  resize(kDefaultWidth, kDefaultHeight);
  runner_ = new PipelineRunner(this);
  timeline_ = new ShowTimeline(this);

  model_ = new StageListModel(session_, this);
  model_->AttachRunner(runner_);
  stage_list_ = new QListView;
  stage_list_->setObjectName(QStringLiteral("stage_list"));
  stage_list_->setModel(model_);
  stage_list_->setItemDelegate(new StageItemDelegate(stage_list_));
  stage_list_->setSelectionMode(QAbstractItemView::SingleSelection);
  stage_list_->setEditTriggers(QAbstractItemView::NoEditTriggers);
  stage_list_->setUniformItemSizes(false);
  connect(stage_list_->selectionModel(), &QItemSelectionModel::currentChanged, this,
          [this](const QModelIndex& current) { ShowRow(current.isValid() ? current.row() : -1); });

  panel_ = new PromptPanel(session_);
  connect(panel_, &PromptPanel::previewRequested, this, [this] { Preview(); });
  connect(panel_, &PromptPanel::safetyRequested, this, [this] { RunSafetyFilter(); });
  connect(panel_, &PromptPanel::exportRequested, this, &MainWindow::ChooseExportFolder);
  connect(panel_, &PromptPanel::cancelRequested, this, &MainWindow::CancelRun);

  left_splitter_ = new QSplitter(Qt::Vertical);
  left_splitter_->setObjectName(QStringLiteral("left_splitter"));
  left_splitter_->addWidget(panel_);
  left_splitter_->addWidget(stage_list_);
  left_splitter_->setStretchFactor(0, 0);
  left_splitter_->setStretchFactor(1, 1);
  auto* left_dock = new QDockWidget(tr("Prompt and pipeline"), this);
  left_dock->setObjectName(QStringLiteral("pipeline_dock"));
  left_dock->setFeatures(QDockWidget::DockWidgetMovable | QDockWidget::DockWidgetFloatable);
  left_dock->setAllowedAreas(Qt::LeftDockWidgetArea | Qt::RightDockWidgetArea);
  left_dock->setWidget(left_splitter_);
  addDockWidget(Qt::LeftDockWidgetArea, left_dock);

  params_area_ = new QScrollArea;
  params_area_->setObjectName(QStringLiteral("params_area"));
  params_area_->setWidgetResizable(true);
  params_area_->setFrameShape(QFrame::NoFrame);
  params_area_->setMinimumWidth(160);
  auto* params_dock = new QDockWidget(tr("Parameters"), this);
  params_dock->setObjectName(QStringLiteral("params_dock"));
  params_dock->setFeatures(QDockWidget::DockWidgetMovable | QDockWidget::DockWidgetFloatable);
  params_dock->setAllowedAreas(Qt::LeftDockWidgetArea | Qt::RightDockWidgetArea);
  params_dock->setWidget(params_area_);
  addDockWidget(Qt::RightDockWidgetArea, params_dock);
  resizeDocks({left_dock, params_dock}, {kLeftDockWidth, kParamsDockWidth}, Qt::Horizontal);

  CreateWorkspace();

  path_label_ = new QLabel;
  path_label_->setObjectName(QStringLiteral("project_path"));
  path_label_->setSizePolicy(QSizePolicy::Ignored, QSizePolicy::Preferred);
  run_status_ = new QLabel;
  run_status_->setObjectName(QStringLiteral("run_status"));
  run_status_->setSizePolicy(QSizePolicy::Ignored, QSizePolicy::Preferred);
  statusBar()->addPermanentWidget(run_status_, 1);
  statusBar()->addPermanentWidget(path_label_, 1);

  CreateMenus();

  connect(runner_, &PipelineRunner::runSucceeded, this, &MainWindow::OnRunSucceeded);
  connect(runner_, &PipelineRunner::runFailed, this, &MainWindow::OnRunFailed);
  connect(runner_, &PipelineRunner::runCancelled, this, &MainWindow::OnRunCancelled);
  connect(
      runner_, &PipelineRunner::stageStarted, this,
      [this](const QString& stage, int index, int count) {
        run_status_->setText(tr("Running %1 (%2 of %3)...").arg(stage).arg(index + 1).arg(count));
      });
  connect(runner_, &PipelineRunner::stageProgress, this,
          [this](const QString& stage, double fraction, const QString& message) {
            run_status_->setText(
                tr("Running %1: %2% %3").arg(stage).arg(qRound(100.0 * fraction)).arg(message));
          });
  connect(runner_, &PipelineRunner::logMessage, this,
          [this](const QString& message) { log_->appendPlainText(message); });

  connect(session_, &ProjectSession::projectReplaced, this, &MainWindow::OnProjectReplaced);
  connect(session_, &ProjectSession::modifiedChanged, this, &MainWindow::UpdateWindowState);
  connect(session_, &ProjectSession::saved, this, &MainWindow::UpdateWindowState);
  connect(session_, &ProjectSession::valueChanged, this, &MainWindow::OnValueChanged);
  OnProjectReplaced();
}

MainWindow::~MainWindow() {
  // Stop a run before the widgets its signals update go away.
  runner_->Cancel();
  runner_->WaitForWorker();
}

void MainWindow::CreateWorkspace() {
  view_ = new ShowView;
  connect(timeline_, &ShowTimeline::timeChanged, view_, &ShowView::SetTime);

  // Camera and display controls above the 3D view.
  auto* view_bar = new QHBoxLayout;
  view_bar->setContentsMargins(0, 0, 0, 0);
  for (render::CameraPreset preset : render::kAllCameraPresets) {
    const QString name = ToQString(render::CameraPresetName(preset));
    auto* button = new QToolButton;
    button->setObjectName(QStringLiteral("camera_") + name);
    button->setText(name.left(1).toUpper() + name.mid(1));
    button->setCheckable(true);
    button->setAutoExclusive(true);
    button->setFocusPolicy(Qt::NoFocus);
    button->setChecked(preset == render::CameraPreset::kAudience);
    connect(button, &QToolButton::clicked, view_,
            [this, preset] { view_->SetCameraPreset(preset); });
    view_bar->addWidget(button);
  }
  auto* which = new QComboBox;
  which->setObjectName(QStringLiteral("displayed_show"));
  which->addItem(tr("Flyable show"));
  which->addItem(tr("Planned formation"));
  which->setToolTip(tr("Which show the view draws once both exist (G toggles)"));
  which->setFocusPolicy(Qt::NoFocus);
  connect(which, &QComboBox::currentIndexChanged, view_,
          [this](int index) { view_->SetPreferPlan(index == 1); });
  auto* shown = new QLabel;
  shown->setObjectName(QStringLiteral("displayed_label"));
  // Its text changes with the show; it must never widen the window.
  shown->setSizePolicy(QSizePolicy::Ignored, QSizePolicy::Preferred);
  shown->setAlignment(Qt::AlignRight | Qt::AlignVCenter);
  view_bar->addWidget(shown, 1);
  view_bar->addWidget(which);
  auto update_shown = [this, shown, which] {
    if (!view_->HasShow()) {
      shown->setText(tr("no show"));
    } else {
      shown->setText(
          view_->DisplayedKind() == DisplayedShow::kSafe
              ? tr("showing: flyable show, %1 drones").arg(view_->Displayed()->DroneCount())
              : tr("showing: planned formation, %1 drones").arg(view_->Displayed()->DroneCount()));
    }
    which->setEnabled(artifacts_.plan && artifacts_.safe);
  };
  connect(view_, &ShowView::cameraChanged, this, update_shown);

  auto* view_box = new QWidget;
  auto* view_layout = new QVBoxLayout(view_box);
  view_layout->setContentsMargins(0, 0, 0, 0);
  view_layout->setSpacing(2);
  view_layout->addLayout(view_bar);
  view_layout->addWidget(view_, 1);

  source_view_ = new SourceVideoView(timeline_);

  timeline_widget_ = new TimelineWidget(timeline_);

  warnings_ = new QListWidget;
  warnings_->setObjectName(QStringLiteral("warnings"));
  warnings_->setWordWrap(true);
  warnings_->setHorizontalScrollBarPolicy(Qt::ScrollBarAlwaysOff);
  connect(warnings_, &QListWidget::itemActivated, this, [this](QListWidgetItem* item) {
    const QVariant time = item->data(kWarningTimeRole);
    if (time.isValid()) timeline_->SetTime(time.toDouble());
  });
  connect(warnings_, &QListWidget::itemClicked, this, [this](QListWidgetItem* item) {
    const QVariant time = item->data(kWarningTimeRole);
    if (time.isValid()) timeline_->SetTime(time.toDouble());
  });
  log_ = new QPlainTextEdit;
  log_->setObjectName(QStringLiteral("log"));
  log_->setReadOnly(true);
  log_->setMaximumBlockCount(kMaxLogLines);
  auto* tabs = new QTabWidget;
  tabs->addTab(warnings_, tr("Warnings"));
  tabs->addTab(log_, tr("Log"));

  certificate_ = new QLabel;
  certificate_->setObjectName(QStringLiteral("certificate"));
  certificate_->setWordWrap(true);
  certificate_->setAlignment(Qt::AlignTop | Qt::AlignLeft);
  certificate_->setTextInteractionFlags(Qt::TextSelectableByMouse);
  certificate_->setMargin(6);
  certificate_->setSizePolicy(QSizePolicy::Ignored, QSizePolicy::Preferred);
  certificate_->setMinimumWidth(220);

  info_splitter_ = new QSplitter(Qt::Horizontal);
  info_splitter_->setObjectName(QStringLiteral("info_splitter"));
  info_splitter_->addWidget(tabs);
  info_splitter_->addWidget(certificate_);
  info_splitter_->setStretchFactor(0, 3);
  info_splitter_->setStretchFactor(1, 2);

  // Under the 3D view: the timeline over the warnings and the certificate, and beside them the
  // source video the formation depicts.
  auto* lower = new QWidget;
  auto* lower_layout = new QVBoxLayout(lower);
  lower_layout->setContentsMargins(0, 0, 0, 0);
  lower_layout->addWidget(timeline_widget_);
  lower_layout->addWidget(info_splitter_, 1);
  view_splitter_ = new QSplitter(Qt::Horizontal);
  view_splitter_->setObjectName(QStringLiteral("view_splitter"));
  view_splitter_->addWidget(lower);
  view_splitter_->addWidget(source_view_);
  view_splitter_->setStretchFactor(0, 3);
  view_splitter_->setStretchFactor(1, 1);

  centre_splitter_ = new QSplitter(Qt::Vertical);
  centre_splitter_->setObjectName(QStringLiteral("centre_splitter"));
  centre_splitter_->addWidget(view_box);
  centre_splitter_->addWidget(view_splitter_);
  centre_splitter_->setStretchFactor(0, 3);
  centre_splitter_->setStretchFactor(1, 1);
  setCentralWidget(centre_splitter_);
  UpdateCertificate();
}

void MainWindow::CreateMenus() {
  QMenu* file = menuBar()->addMenu(tr("&File"));
  QAction* new_action = file->addAction(tr("&New Project..."), this, &MainWindow::NewProject);
  new_action->setShortcut(QKeySequence::New);
  QAction* open_action =
      file->addAction(tr("&Open Project..."), this, &MainWindow::ChooseAndOpenProject);
  open_action->setShortcut(QKeySequence::Open);
  save_action_ = file->addAction(tr("&Save"), this, [this] { Save(); });
  save_action_->setShortcut(QKeySequence::Save);
  file->addSeparator();
  QAction* quit_action = file->addAction(tr("&Quit"), this, &QWidget::close);
  quit_action->setShortcut(QKeySequence::Quit);
  quit_action->setMenuRole(QAction::QuitRole);

  QMenu* run = menuBar()->addMenu(tr("&Run"));
  preview_action_ = run->addAction(tr("&Preview"), this, [this] { Preview(); });
  preview_action_->setShortcuts(
      {QKeySequence(Qt::CTRL | Qt::Key_Return), QKeySequence(Qt::CTRL | Qt::Key_Enter)});
  preview_action_->setShortcutContext(Qt::WindowShortcut);
  safety_action_ = run->addAction(tr("Run &safety filter"), this, [this] { RunSafetyFilter(); });
  safety_action_->setShortcut(QKeySequence(Qt::CTRL | Qt::SHIFT | Qt::Key_Return));
  export_action_ = run->addAction(tr("&Export..."), this, &MainWindow::ChooseExportFolder);
  export_action_->setShortcut(QKeySequence(Qt::CTRL | Qt::Key_E));
  run->addSeparator();
  cancel_action_ = run->addAction(tr("&Cancel"), this, &MainWindow::CancelRun);
  cancel_action_->setShortcut(QKeySequence(Qt::Key_Escape));
  cancel_action_->setShortcutContext(Qt::WindowShortcut);

  QMenu* view = menuBar()->addMenu(tr("&View"));
  QAction* play = view->addAction(tr("&Play / pause"), timeline_, &ShowTimeline::TogglePlaying);
  play->setShortcut(QKeySequence(Qt::Key_Space));
  QAction* forward =
      view->addAction(tr("Frame &forward"), timeline_, [this] { timeline_->StepFrames(1); });
  forward->setShortcut(QKeySequence(Qt::Key_Right));
  QAction* back =
      view->addAction(tr("Frame &back"), timeline_, [this] { timeline_->StepFrames(-1); });
  back->setShortcut(QKeySequence(Qt::Key_Left));
  view->addSeparator();
  int key = Qt::Key_1;
  for (render::CameraPreset preset : render::kAllCameraPresets) {
    const QString name = ToQString(render::CameraPresetName(preset));
    QAction* camera = view->addAction(
        tr("%1 camera").arg(name.left(1).toUpper() + name.mid(1)), this, [this, preset, name] {
          view_->SetCameraPreset(preset);
          if (auto* b = findChild<QToolButton*>(QStringLiteral("camera_") + name)) {
            b->setChecked(true);
          }
        });
    camera->setShortcut(QKeySequence(key++));
  }
  view->addSeparator();
  show_plan_action_ = view->addAction(tr("Show the planned formation"));
  show_plan_action_->setCheckable(true);
  show_plan_action_->setShortcut(QKeySequence(Qt::Key_G));
  connect(show_plan_action_, &QAction::toggled, this, [this](bool on) {
    if (auto* which = findChild<QComboBox*>(QStringLiteral("displayed_show"))) {
      which->setCurrentIndex(on ? 1 : 0);
    }
  });
  trails_action_ = view->addAction(tr("&Trails"));
  trails_action_->setCheckable(true);
  allocation_action_ = view->addAction(tr("&Allocation colours"));
  allocation_action_->setCheckable(true);
  auto apply_options = [this] {
    render::ShowRenderOptions options = view_->RenderOptions();
    options.trail_s = trails_action_->isChecked() ? kTrailSeconds : 0.0;
    options.drone_style = allocation_action_->isChecked() ? render::DroneStyle::kAllocation
                                                          : render::DroneStyle::kLit;
    view_->SetRenderOptions(options);
  };
  connect(trails_action_, &QAction::toggled, this, apply_options);
  connect(allocation_action_, &QAction::toggled, this, apply_options);
}

void MainWindow::RestoreSettings(const QSettings& settings) {
  restoreGeometry(settings.value(kGeometryKey).toByteArray());
  restoreState(settings.value(kStateKey).toByteArray());
  left_splitter_->restoreState(settings.value(kLeftSplitterKey).toByteArray());
  centre_splitter_->restoreState(settings.value(kCentreSplitterKey).toByteArray());
  view_splitter_->restoreState(settings.value(kViewSplitterKey).toByteArray());
  info_splitter_->restoreState(settings.value(kInfoSplitterKey).toByteArray());
  if (auto preset = render::ParseCameraPreset(
          ToStdString(settings.value(kCameraKey, QStringLiteral("audience")).toString()))) {
    view_->SetCameraPreset(*preset);
    if (auto* button = findChild<QToolButton*>(QStringLiteral("camera_") +
                                               ToQString(render::CameraPresetName(*preset)))) {
      button->setChecked(true);
    }
  }
  trails_action_->setChecked(settings.value(kTrailsKey, false).toBool());
  allocation_action_->setChecked(settings.value(kAllocationKey, false).toBool());
  timeline_->SetSpeed(settings.value(kSpeedKey, 1.0).toDouble());
  timeline_->SetLoop(settings.value(kLoopKey, false).toBool());
}

void MainWindow::SaveSettings(QSettings& settings) const {
  settings.setValue(kGeometryKey, saveGeometry());
  settings.setValue(kStateKey, saveState());
  settings.setValue(kLeftSplitterKey, left_splitter_->saveState());
  settings.setValue(kCentreSplitterKey, centre_splitter_->saveState());
  settings.setValue(kViewSplitterKey, view_splitter_->saveState());
  settings.setValue(kInfoSplitterKey, info_splitter_->saveState());
  settings.setValue(kCameraKey, ToQString(render::CameraPresetName(view_->CameraPresetUsed())));
  settings.setValue(kTrailsKey, trails_action_->isChecked());
  settings.setValue(kAllocationKey, allocation_action_->isChecked());
  settings.setValue(kSpeedKey, timeline_->Speed());
  settings.setValue(kLoopKey, timeline_->Loops());
  if (session_->HasProject()) {
    settings.setValue(QLatin1String(kLastProjectKey), QDir(session_->ProjectDir()).absolutePath());
  }
}

bool MainWindow::OpenProject(const QString& dir) {
  if (runner_->IsRunning()) return false;
  if (auto opened = session_->Open(dir); !opened) {
    QMessageBox::critical(this, tr("Cannot open project"), ErrorText(opened.error()));
    return false;
  }
  OfferRecovery();
  return true;
}

bool MainWindow::OpenOrCreateProject(const QString& dir) {
  if (runner_->IsRunning()) return false;
  if (auto opened = session_->OpenOrCreate(QDir(dir).absolutePath()); !opened) {
    QMessageBox::critical(this, tr("Cannot open project"), ErrorText(opened.error()));
    return false;
  }
  OfferRecovery();
  return true;
}

void MainWindow::OfferRecovery() {
  if (!session_->HasRecovery()) return;
  const auto answer = QMessageBox::question(
      this, tr("Unsaved edits found"),
      tr("The project \"%1\" has edits that were never saved (%2). Restore them?")
          .arg(session_->ProjectName(), ToQString(kRecoveryFileName)),
      QMessageBox::Yes | QMessageBox::No, QMessageBox::Yes);
  if (answer == QMessageBox::Yes) {
    if (auto restored = session_->RestoreRecovery(); !restored) {
      QMessageBox::warning(this, tr("Cannot restore the edits"), ErrorText(restored.error()));
    }
  } else {
    session_->DropRecovery();
  }
}

void MainWindow::NewProject() {
  if (!ConfirmDiscard()) return;
  const QString dir = QFileDialog::getExistingDirectory(
      this, tr("Choose an empty folder for the new project"), QDir::homePath());
  if (dir.isEmpty()) return;
  if (auto created = session_->Create(dir); !created) {
    QMessageBox::critical(this, tr("Cannot create project"), ErrorText(created.error()));
  }
}

void MainWindow::ChooseAndOpenProject() {
  if (!ConfirmDiscard()) return;
  const QString dir = QFileDialog::getExistingDirectory(
      this, tr("Open a project folder (it holds project.json)"),
      session_->HasProject() ? session_->ProjectDir() : QDir::homePath());
  if (!dir.isEmpty()) OpenProject(dir);
}

bool MainWindow::Save() {
  if (auto ok = session_->Save(); !ok) {
    QMessageBox::critical(this, tr("Cannot save project"), ErrorText(ok.error()));
    return false;
  }
  statusBar()->showMessage(
      tr("Saved %1")
          .arg(QDir(session_->ProjectDir()).filePath(ToQString(pipeline::kProjectFileName))),
      3000);
  return true;
}

bool MainWindow::ConfirmDiscard() {
  if (!session_->IsModified()) return true;
  const auto answer = QMessageBox::warning(
      this, tr("Unsaved changes"),
      tr("The project \"%1\" has unsaved changes. Save them?").arg(session_->ProjectName()),
      QMessageBox::Save | QMessageBox::Discard | QMessageBox::Cancel, QMessageBox::Save);
  if (answer == QMessageBox::Save) return Save();
  if (answer == QMessageBox::Discard) {
    session_->DropRecovery();
    return true;
  }
  return false;
}

void MainWindow::closeEvent(QCloseEvent* event) {
  if (!ConfirmDiscard()) {
    event->ignore();
    return;
  }
  runner_->Cancel();
  QSettings settings;
  SaveSettings(settings);
  event->accept();
}

void MainWindow::SelectEntry(const QString& name) {
  const int row = model_->RowOf(name);
  if (row < 0) return;
  stage_list_->setCurrentIndex(model_->index(row));
  // currentChanged does not fire when the entry is already current: show it anyway.
  if (!page_ || page_->Group() != name) ShowRow(row);
}

void MainWindow::ShowRow(int row) {
  if (row < 0 || row >= model_->rowCount() || !session_->HasProject()) {
    ShowWelcome();
    return;
  }
  const QModelIndex index = model_->index(row);
  const QString group = index.data(StageListModel::kNameRole).toString();
  const QString cache_status = index.data(StageListModel::kCacheStatusRole).toString();
  page_ = new StagePage(session_, group, cache_status);
  connect(page_, &StagePage::valueEdited, this, &MainWindow::ApplyEdit);
  params_area_->setWidget(page_);  // deletes the previous page
}

void MainWindow::ShowWelcome() {
  page_ = nullptr;
  auto* welcome = new QWidget;
  welcome->setObjectName(QStringLiteral("welcome"));
  auto* layout = new QVBoxLayout(welcome);
  layout->addStretch(1);
  auto* title = new QLabel(tr("No project open"), welcome);
  QFont font = title->font();
  font.setPointSizeF(font.pointSizeF() * 1.5);
  font.setBold(true);
  title->setFont(font);
  title->setAlignment(Qt::AlignCenter);
  layout->addWidget(title);
  auto* text = new QLabel(tr("A project is a folder holding project.json and its cached results. "
                             "Create one, or open an existing one."),
                          welcome);
  text->setWordWrap(true);
  text->setAlignment(Qt::AlignCenter);
  layout->addWidget(text);
  auto* buttons = new QHBoxLayout;
  buttons->addStretch(1);
  auto* new_button = new QPushButton(tr("New Project..."), welcome);
  connect(new_button, &QPushButton::clicked, this, &MainWindow::NewProject);
  auto* open_button = new QPushButton(tr("Open Project..."), welcome);
  connect(open_button, &QPushButton::clicked, this, &MainWindow::ChooseAndOpenProject);
  buttons->addWidget(new_button);
  buttons->addWidget(open_button);
  buttons->addStretch(1);
  layout->addLayout(buttons);
  layout->addStretch(2);
  params_area_->setWidget(welcome);
}

void MainWindow::ApplyEdit(const QString& dotted_name, const QJsonValue& value) {
  StagePage* page = page_;
  editing_from_page_ = true;
  const auto applied = session_->SetFromQt(dotted_name, value);
  editing_from_page_ = false;
  if (!page) return;
  const QString message = applied ? QString() : ErrorText(applied.error());
  const QString field = dotted_name.section(QLatin1Char('.'), 1);
  if (field == QStringLiteral("backend")) {
    page->SetBackendError(message);
  } else {
    page->Form()->SetFieldError(field, message);
  }
  if (!applied) statusBar()->showMessage(message, kStatusMessageMs);
}

void MainWindow::OnValueChanged(const QString& dotted_name) {
  // An edit made elsewhere (the prompt panel, a restored adjustment) shows on the open page.
  if (editing_from_page_ || !page_) return;
  const QString group = dotted_name.section(QLatin1Char('.'), 0, 0);
  if (group == page_->Group()) page_->Form()->SetValues(session_->ValuesFor(ToStdString(group)));
}

void MainWindow::OnProjectReplaced() {
  UpdateWindowState();
  if (session_->HasProject()) {
    const QModelIndex current = stage_list_->currentIndex();
    if (current.isValid()) {
      ShowRow(current.row());
    } else {
      SelectEntry(ToQString(kProjectGroup));
    }
  } else {
    stage_list_->setCurrentIndex(QModelIndex());
    ShowWelcome();
  }
  LoadCachedArtifacts();
}

void MainWindow::UpdateWindowState() {
  const bool has_project = session_->HasProject();
  const bool running = runner_->IsRunning();
  save_action_->setEnabled(has_project);
  for (QAction* action : {preview_action_, safety_action_, export_action_}) {
    if (action) action->setEnabled(has_project && !running);
  }
  if (cancel_action_) cancel_action_->setEnabled(running);
  panel_->SetRunning(running);
  setWindowTitle(has_project ? tr("%1[*] - SWAN Studio").arg(session_->ProjectName())
                             : tr("SWAN Studio"));
  setWindowModified(session_->IsModified());
  path_label_->setText(has_project ? tr("Project: %1").arg(session_->ProjectDir())
                                   : tr("No project open"));
}

bool MainWindow::Preview() { return StartRun(QStringLiteral("plan"), PendingAction::kPreview); }

bool MainWindow::RunSafetyFilter() {
  return StartRun(QStringLiteral("report"), PendingAction::kSafety);
}

bool MainWindow::ExportTo(const QString& target) {
  if (target.isEmpty()) return false;
  export_target_ = target;
  return StartRun(QStringLiteral("export"), PendingAction::kExport);
}

void MainWindow::ChooseExportFolder() {
  if (!session_->HasProject() || runner_->IsRunning()) return;
  const QString dir = QFileDialog::getExistingDirectory(
      this, tr("Export the show files into this folder"),
      QDir(session_->ProjectDir()).filePath(QStringLiteral("exports")));
  if (!dir.isEmpty()) ExportTo(dir);
}

void MainWindow::CancelRun() {
  if (!runner_->IsRunning()) return;
  runner_->Cancel();
  run_status_->setText(tr("Cancelling..."));
}

bool MainWindow::StartRun(const QString& to_stage, PendingAction action) {
  const pipeline::Project* project = session_->CurrentProject();
  if (!project || runner_->IsRunning()) return false;
  pipeline::RunRequest request;
  request.to = ToStdString(to_stage);
  if (!runner_->Start(session_->Registry(), *project, request)) return false;
  pending_ = action;
  log_->appendPlainText(tr("--- run up to '%1' ---").arg(to_stage));
  run_status_->setText(tr("Starting..."));
  UpdateWindowState();
  return true;
}

void MainWindow::OnRunSucceeded() {
  const PendingAction action = std::exchange(pending_, PendingAction::kNone);
  const auto& summary = runner_->LastSummary();
  if (summary && !summary->adjustments.empty()) {
    for (const auto& adjustment : summary->adjustments) {
      log_->appendPlainText(tr("%1.%2 = %3: %4")
                                .arg(ToQString(adjustment.stage), ToQString(adjustment.param),
                                     ToQString(adjustment.value.dump()),
                                     ToQString(adjustment.reason)));
    }
    if (auto ok = session_->ApplyAdjustments(summary->adjustments); !ok) {
      log_->appendPlainText(ErrorText(ok.error()));
    }
    // The adjusted settings are what ran: their artifacts are cached.
    model_->RefreshCacheStatus();
  }
  UpdateWindowState();
  QString message;
  if (summary && !summary->Complete()) {
    message = tr("Stopped before stage '%1': not available in this build")
                  .arg(ToQString(summary->unavailable.front()));
  }
  auto loaded = LoadProjectArtifacts(runner_->LastReports());
  if (!loaded) {
    QMessageBox::warning(this, tr("Cannot show the results"), ErrorText(loaded.error()));
    Q_EMIT runEnded(false);
    return;
  }
  ShowArtifacts(std::move(*loaded));
  if (action == PendingAction::kExport) {
    if (artifacts_.export_dir.empty()) {
      message = tr("The export stage did not run; nothing was written");
    } else {
      auto copied = CopyExportFiles(artifacts_.export_dir, ToPath(export_target_));
      if (!copied) {
        QMessageBox::critical(this, tr("Cannot write the show files"), ErrorText(copied.error()));
        Q_EMIT runEnded(false);
        return;
      }
      last_export_dir_ = export_target_;
      message = tr("Exported %1 files to %2").arg(*copied).arg(export_target_);
    }
  }
  if (message.isEmpty()) {
    message = action == PendingAction::kPreview  ? tr("Preview ready: the planned formation")
              : action == PendingAction::kSafety ? tr("Safety filter done: the flyable show")
                                                 : tr("Done");
  }
  run_status_->setText(message);
  statusBar()->showMessage(message, kStatusMessageMs);
  Q_EMIT runEnded(true);
}

void MainWindow::OnRunFailed(const QString& stage, const QString& message) {
  pending_ = PendingAction::kNone;
  UpdateWindowState();
  const QString text = stage.isEmpty() ? message : tr("Stage '%1' failed: %2").arg(stage, message);
  run_status_->setText(text);
  log_->appendPlainText(text);
  statusBar()->showMessage(text, kStatusMessageMs);
  // Earlier stages' results are still good: keep showing what they produced.
  if (auto loaded = LoadProjectArtifacts(runner_->LastReports()); loaded && loaded->plan) {
    ShowArtifacts(std::move(*loaded));
  }
  Q_EMIT runEnded(false);
}

void MainWindow::OnRunCancelled(const QString& stage) {
  pending_ = PendingAction::kNone;
  UpdateWindowState();
  const QString text = stage.isEmpty()
                           ? tr("Cancelled")
                           : tr("Cancelled in stage '%1'; earlier results are kept").arg(stage);
  run_status_->setText(text);
  log_->appendPlainText(text);
  Q_EMIT runEnded(false);
}

void MainWindow::LoadCachedArtifacts() {
  const pipeline::Project* project = session_->CurrentProject();
  if (!project) {
    ShowArtifacts({});
    return;
  }
  // The stage list checked the cache when the project was replaced (it is connected first).
  auto loaded = LoadProjectArtifacts(model_->CachedReports());
  if (!loaded) {
    statusBar()->showMessage(ErrorText(loaded.error()), kStatusMessageMs);
    ShowArtifacts({});
    return;
  }
  ShowArtifacts(std::move(*loaded));
}

void MainWindow::ShowArtifacts(ProjectArtifacts artifacts) {
  const bool had_show = artifacts_.plan || artifacts_.safe;
  artifacts_ = std::move(artifacts);
  view_->SetShows(artifacts_.plan, artifacts_.safe);
  const Show* shown = artifacts_.safe ? artifacts_.safe.get() : artifacts_.plan.get();
  ShowPhases phases;
  if (shown) phases = ComputeShowPhases(*shown);
  phases.time_map = artifacts_.time_map;
  phases.video_fps = artifacts_.clip ? artifacts_.clip->fps : 0.0;
  timeline_->SetShow(phases);
  // A first show opens in the middle of its formation (the whole show's middle without one):
  // with the tempo's long takeoffs and landings, the show's middle can be dark.
  if (shown && !had_show) {
    timeline_->SetTime(phases.HasFormation()
                           ? 0.5 * (phases.formation_begin_s + phases.formation_end_s)
                           : 0.5 * shown->duration_s);
  }
  view_->SetTime(timeline_->TimeS());
  source_view_->SetSource(artifacts_.clip, artifacts_.masks_dir, artifacts_.tracks);
  UpdateWarnings();
  UpdateCertificate();
  Q_EMIT view_->cameraChanged();
}

void MainWindow::UpdateWarnings() {
  warnings_->clear();
  std::vector<TimelineMarker> markers;
  const double clip_s = artifacts_.clip ? artifacts_.clip->DurationS() : 0.0;
  for (const StageDiagnostic& entry : artifacts_.diagnostics) {
    const Diagnostic& d = entry.diagnostic;
    if (d.severity == Severity::kInfo) continue;
    std::optional<double> show_time;
    if (d.time_s) {
      show_time = IsVideoTimeStage(entry.stage)
                      ? ShowTimeOfVideoTime(timeline_->Phases(), *d.time_s, clip_s)
                      : *d.time_s;
    }
    QString text = QStringLiteral("[%1] ").arg(ToQString(entry.stage));
    if (show_time) text += QStringLiteral("%1 s  ").arg(*show_time, 0, 'f', 2);
    if (d.drone) text += tr("drone %1: ").arg(*d.drone);
    text += ToQString(d.message);
    auto* item = new QListWidgetItem(text, warnings_);
    item->setToolTip(ToQString(d.ToString()));
    if (show_time) {
      item->setData(kWarningTimeRole, *show_time);
      markers.push_back({*show_time, MarkerKind::kWarning, ToQString(d.message)});
    }
  }
  if (artifacts_.certificate && artifacts_.certificate->min_envelope_distance.drone >= 0) {
    const Extreme& e = artifacts_.certificate->min_envelope_distance;
    markers.push_back({e.time_s, MarkerKind::kClosestApproach,
                       tr("closest approach: %1 envelopes, drones %2 and %3")
                           .arg(e.value, 0, 'f', 3)
                           .arg(e.drone)
                           .arg(e.other_drone)});
  }
  if (warnings_->count() == 0) {
    auto* item = new QListWidgetItem(tr("No warnings"), warnings_);
    item->setFlags(Qt::NoItemFlags);
  }
  timeline_->SetMarkers(std::move(markers));
}

void MainWindow::UpdateCertificate() {
  if (!artifacts_.certificate) {
    certificate_->setText(
        artifacts_.plan
            ? tr("<b>Not certified yet.</b><br>This is the unconstrained plan. Run the safety "
                 "filter to get the flyable show and its certificate.")
            : tr("<b>No show yet.</b><br>Preview plans the formation from the prompt."));
    certificate_->setStyleSheet(QString());
    return;
  }
  const SafetyCertificate& c = *artifacts_.certificate;
  QString text =
      c.passed ? tr("<b style='color:#2e9e4f'>Certificate: PASSED</b>")
               : tr("<b style='color:#d04040'>Certificate: FAILED</b> (the show is not exported)");
  text += tr("<br>Closest approach: %1 envelope radii")
              .arg(FormatExtreme(c.min_envelope_distance, QString()));
  text += tr("<br>Max speed: %1 (limit %2 m/s)")
              .arg(FormatExtreme(c.max_speed_mps, QStringLiteral(" m/s")))
              .arg(c.limits.max_speed_mps, 0, 'f', 2);
  text += tr("<br>Max acceleration: %1 (limit %2 m/s\u00b2)")
              .arg(FormatExtreme(c.max_accel_mps2, QStringLiteral(" m/s\u00b2")))
              .arg(c.limits.max_accel_mps2, 0, 'f', 2);
  text += tr("<br>Geofence margin: %1")
              .arg(FormatExtreme(c.min_geofence_margin_m, QStringLiteral(" m")));
  text += QStringLiteral("<br><small>%1</small>").arg(ToQString(c.method).toHtmlEscaped());
  certificate_->setText(text);
}

}  // namespace swan::ui
