// SWAN Studio's main window: the two-step workflow of DESIGN.md in one window.
//
//   left dock    the prompt panel (prompt, video source, drones, vehicle, seed; Preview, Run
//                safety filter, Export..., Cancel) above the pipeline's stage list with live state
//   centre       the 3D show view; under it the timeline over the warnings / log and the
//                certificate, with the source video beside them
//   right dock   the parameter page of the selected stage list entry (the descriptor-table forms)
//
// Menus: File (New Project..., Open Project..., Save, Quit), Run (Preview Ctrl+Return, Run safety
// filter Ctrl+Shift+Return, Export... Ctrl+E, Cancel Esc), View (Play/pause Space, frame steps
// Left/Right, cameras 1/2/3, planned or flyable show, trails, allocation colours).
// Title: "<project>[*] - SWAN Studio", the * marking unsaved changes. Closing with unsaved
// changes asks to save, discard or cancel; meanwhile the edits live in the project's recovery
// file (project_session.h), and opening a project with one offers to restore it.
//
// The window is glue: runs go through the PipelineRunner (core/pipeline on a worker thread),
// edits through the ProjectSession, state through the view-models (StageListModel,
// ShowTimeline); the window only connects them and shows their errors.
#pragma once

#include <QJsonValue>
#include <QMainWindow>
#include <QString>
#include <optional>

#include "ui/project_artifacts.h"

class QAction;
class QLabel;
class QListView;
class QListWidget;
class QPlainTextEdit;
class QScrollArea;
class QSettings;
class QSplitter;

namespace swan::ui {

class PipelineRunner;
class ProjectSession;
class PromptPanel;
class ShowTimeline;
class ShowView;
class SourceVideoView;
class StageListModel;
class StagePage;
class TimelineWidget;

class MainWindow : public QMainWindow {
  Q_OBJECT

 public:
  // `session` must outlive the window.
  explicit MainWindow(ProjectSession* session, QWidget* parent = nullptr);
  ~MainWindow() override;

  // Opens the project in `dir`; on failure shows an error dialog and keeps what was open.
  bool OpenProject(const QString& dir);
  // Opens `dir`, creating a default project there first when it holds none (the new user's
  // out/default); an error dialog on failure.
  bool OpenOrCreateProject(const QString& dir);

  // Window geometry, dock and splitter layout, view options (QSettings of the application).
  void RestoreSettings(const QSettings& settings);
  void SaveSettings(QSettings& settings) const;

  // The workflow's actions, as the buttons and shortcuts trigger them. Each returns false (and
  // does nothing) while a run is in progress or without a project.
  bool Preview();
  bool RunSafetyFilter();
  // Runs up to the export stage, then copies its files into `target`.
  bool ExportTo(const QString& target);
  void CancelRun();

  [[nodiscard]] QListView* StageList() const { return stage_list_; }
  [[nodiscard]] StageListModel* Model() const { return model_; }
  // The page of the parameters dock; nullptr while the welcome page shows.
  [[nodiscard]] StagePage* CurrentPage() const { return page_; }
  // Selects the entry `name` ("project" or a stage name) and shows its page.
  void SelectEntry(const QString& name);
  [[nodiscard]] QAction* SaveAction() const { return save_action_; }
  [[nodiscard]] QAction* PreviewAction() const { return preview_action_; }
  [[nodiscard]] QAction* CancelAction() const { return cancel_action_; }
  [[nodiscard]] PipelineRunner* Runner() const { return runner_; }
  [[nodiscard]] PromptPanel* Panel() const { return panel_; }
  [[nodiscard]] ShowView* View() const { return view_; }
  [[nodiscard]] ShowTimeline* Timeline() const { return timeline_; }
  [[nodiscard]] TimelineWidget* TimelineControls() const { return timeline_widget_; }
  [[nodiscard]] SourceVideoView* SourceView() const { return source_view_; }
  [[nodiscard]] QListWidget* WarningsList() const { return warnings_; }
  [[nodiscard]] QLabel* CertificateLabel() const { return certificate_; }
  [[nodiscard]] QLabel* RunStatusLabel() const { return run_status_; }
  // What the window shows now (the last run's or the opened project's cached artifacts).
  [[nodiscard]] const ProjectArtifacts& Artifacts() const { return artifacts_; }
  // The folder the last export was copied to (empty before one).
  [[nodiscard]] const QString& LastExportDir() const { return last_export_dir_; }

 Q_SIGNALS:
  // A run requested by the window ended (after the window has taken in its results).
  void runEnded(bool succeeded);

 protected:
  void closeEvent(QCloseEvent* event) override;

 private:
  enum class PendingAction { kNone, kPreview, kSafety, kExport };

  void CreateMenus();
  void CreateWorkspace();
  void NewProject();
  void ChooseAndOpenProject();
  void ChooseExportFolder();
  bool Save();
  // True when there are no unsaved changes, or the user saved or discarded them.
  bool ConfirmDiscard();
  void OfferRecovery();
  void ShowRow(int row);
  void ShowWelcome();
  void ApplyEdit(const QString& dotted_name, const QJsonValue& value);
  void OnValueChanged(const QString& dotted_name);
  void OnProjectReplaced();
  void UpdateWindowState();
  bool StartRun(const QString& to_stage, PendingAction action);
  void OnRunSucceeded();
  void OnRunFailed(const QString& stage, const QString& message);
  void OnRunCancelled(const QString& stage);
  void LoadCachedArtifacts();
  void ShowArtifacts(ProjectArtifacts artifacts);
  void UpdateCertificate();
  void UpdateWarnings();

  ProjectSession* session_;
  PipelineRunner* runner_ = nullptr;
  StageListModel* model_ = nullptr;
  ShowTimeline* timeline_ = nullptr;
  PromptPanel* panel_ = nullptr;
  QListView* stage_list_ = nullptr;
  QSplitter* left_splitter_ = nullptr;
  QSplitter* centre_splitter_ = nullptr;
  QSplitter* view_splitter_ = nullptr;
  QSplitter* info_splitter_ = nullptr;
  ShowView* view_ = nullptr;
  SourceVideoView* source_view_ = nullptr;
  TimelineWidget* timeline_widget_ = nullptr;
  QListWidget* warnings_ = nullptr;
  QLabel* certificate_ = nullptr;
  QPlainTextEdit* log_ = nullptr;
  QLabel* run_status_ = nullptr;
  QScrollArea* params_area_ = nullptr;
  StagePage* page_ = nullptr;
  QLabel* path_label_ = nullptr;
  QAction* save_action_ = nullptr;
  QAction* preview_action_ = nullptr;
  QAction* safety_action_ = nullptr;
  QAction* export_action_ = nullptr;
  QAction* cancel_action_ = nullptr;
  QAction* show_plan_action_ = nullptr;
  QAction* trails_action_ = nullptr;
  QAction* allocation_action_ = nullptr;

  ProjectArtifacts artifacts_;
  PendingAction pending_ = PendingAction::kNone;
  QString export_target_;
  QString last_export_dir_;
  // True while an edit from the parameters page is applied (the page already shows it).
  bool editing_from_page_ = false;
};

}  // namespace swan::ui
