#include "ui/main_window.h"

#include <QAction>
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
#include <QMenu>
#include <QMenuBar>
#include <QMessageBox>
#include <QPushButton>
#include <QScrollArea>
#include <QStatusBar>
#include <QVBoxLayout>

#include "ui/param_form.h"
#include "ui/project_session.h"
#include "ui/qt_adapter.h"
#include "ui/stage_item_delegate.h"
#include "ui/stage_list_model.h"
#include "ui/stage_page.h"

namespace swan::ui {
namespace {

constexpr int kDefaultWidth = 1100;
constexpr int kDefaultHeight = 720;
constexpr int kStageListWidth = 260;

}  // namespace

MainWindow::MainWindow(ProjectSession* session, QWidget* parent)
    : QMainWindow(parent), session_(session) {
  resize(kDefaultWidth, kDefaultHeight);

  model_ = new StageListModel(session_, this);
  stage_list_ = new QListView;
  stage_list_->setObjectName(QStringLiteral("stage_list"));
  stage_list_->setModel(model_);
  stage_list_->setItemDelegate(new StageItemDelegate(stage_list_));
  stage_list_->setSelectionMode(QAbstractItemView::SingleSelection);
  stage_list_->setEditTriggers(QAbstractItemView::NoEditTriggers);
  stage_list_->setUniformItemSizes(false);
  connect(stage_list_->selectionModel(), &QItemSelectionModel::currentChanged, this,
          [this](const QModelIndex& current) { ShowRow(current.isValid() ? current.row() : -1); });

  auto* dock = new QDockWidget(tr("Pipeline"), this);
  dock->setObjectName(QStringLiteral("pipeline_dock"));
  dock->setFeatures(QDockWidget::DockWidgetMovable | QDockWidget::DockWidgetFloatable);
  dock->setAllowedAreas(Qt::LeftDockWidgetArea | Qt::RightDockWidgetArea);
  dock->setWidget(stage_list_);
  addDockWidget(Qt::LeftDockWidgetArea, dock);
  resizeDocks({dock}, {kStageListWidth}, Qt::Horizontal);

  centre_ = new QScrollArea;
  centre_->setWidgetResizable(true);
  centre_->setFrameShape(QFrame::NoFrame);
  setCentralWidget(centre_);

  path_label_ = new QLabel;
  path_label_->setObjectName(QStringLiteral("project_path"));
  statusBar()->addPermanentWidget(path_label_, 1);

  CreateMenus();

  connect(session_, &ProjectSession::projectReplaced, this, &MainWindow::OnProjectReplaced);
  connect(session_, &ProjectSession::modifiedChanged, this, &MainWindow::UpdateWindowState);
  connect(session_, &ProjectSession::saved, this, &MainWindow::UpdateWindowState);
  OnProjectReplaced();
}

MainWindow::~MainWindow() = default;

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
}

bool MainWindow::OpenProject(const QString& dir) {
  if (auto opened = session_->Open(dir); !opened) {
    QMessageBox::critical(this, tr("Cannot open project"), ErrorText(opened.error()));
    return false;
  }
  return true;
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
  return answer == QMessageBox::Discard;
}

void MainWindow::closeEvent(QCloseEvent* event) {
  if (ConfirmDiscard()) {
    event->accept();
  } else {
    event->ignore();
  }
}

void MainWindow::SelectEntry(const QString& name) {
  const int row = model_->RowOf(name);
  if (row < 0) return;
  stage_list_->setCurrentIndex(model_->index(row));
  // currentChanged does not fire when the entry is already current: show it anyway.
  if (!page_ || page_->Group() != name) ShowRow(row);
}

void MainWindow::ShowRow(int row) {
  if (row < 0 || row >= model_->rowCount()) {
    ShowWelcome();
    return;
  }
  const QModelIndex index = model_->index(row);
  const QString group = index.data(StageListModel::kNameRole).toString();
  const QString cache_status = index.data(StageListModel::kCacheStatusRole).toString();
  page_ = new StagePage(session_, group, cache_status);
  connect(page_, &StagePage::valueEdited, this, &MainWindow::ApplyEdit);
  centre_->setWidget(page_);  // deletes the previous page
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
  centre_->setWidget(welcome);
}

void MainWindow::ApplyEdit(const QString& dotted_name, const QJsonValue& value) {
  StagePage* page = page_;
  const auto applied = session_->SetFromQt(dotted_name, value);
  if (!page) return;
  const QString message = applied ? QString() : ErrorText(applied.error());
  const QString field = dotted_name.section(QLatin1Char('.'), 1);
  if (field == QStringLiteral("backend")) {
    page->SetBackendError(message);
  } else {
    page->Form()->SetFieldError(field, message);
  }
  if (!applied) statusBar()->showMessage(message, 5000);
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
}

void MainWindow::UpdateWindowState() {
  const bool has_project = session_->HasProject();
  save_action_->setEnabled(has_project);
  setWindowTitle(has_project ? tr("%1[*] - SWAN Studio").arg(session_->ProjectName())
                             : tr("SWAN Studio"));
  setWindowModified(session_->IsModified());
  path_label_->setText(has_project ? tr("Project: %1").arg(session_->ProjectDir())
                                   : tr("No project open"));
}

}  // namespace swan::ui
