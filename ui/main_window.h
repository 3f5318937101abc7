// SWAN Studio's main window: File menu (New Project..., Open Project..., Save, Quit), the pipeline
// stage list in the left dock and, in the centre, the page of the selected entry (project settings
// or one stage). Title: "<project>[*] - SWAN Studio", the * marking unsaved changes; the status
// bar shows the project folder. Closing with unsaved changes asks to save, discard or cancel.
//
// The window is glue: every edit goes to the ProjectSession, and every error shown comes from it.
#pragma once

#include <QJsonValue>
#include <QMainWindow>
#include <QString>

class QAction;
class QLabel;
class QListView;
class QScrollArea;

namespace swan::ui {

class ProjectSession;
class StageListModel;
class StagePage;

class MainWindow : public QMainWindow {
  Q_OBJECT

 public:
  // `session` must outlive the window.
  explicit MainWindow(ProjectSession* session, QWidget* parent = nullptr);
  ~MainWindow() override;

  // Opens the project in `dir`; on failure shows an error dialog and keeps what was open.
  bool OpenProject(const QString& dir);

  [[nodiscard]] QListView* StageList() const { return stage_list_; }
  [[nodiscard]] StageListModel* Model() const { return model_; }
  // The page in the centre; nullptr while the welcome page shows.
  [[nodiscard]] StagePage* CurrentPage() const { return page_; }
  // Selects the entry `name` ("project" or a stage name) and shows its page.
  void SelectEntry(const QString& name);
  [[nodiscard]] QAction* SaveAction() const { return save_action_; }

 protected:
  void closeEvent(QCloseEvent* event) override;

 private:
  void CreateMenus();
  void NewProject();
  void ChooseAndOpenProject();
  bool Save();
  // True when there are no unsaved changes, or the user saved or discarded them.
  bool ConfirmDiscard();
  void ShowRow(int row);
  void ShowWelcome();
  void ApplyEdit(const QString& dotted_name, const QJsonValue& value);
  void OnProjectReplaced();
  void UpdateWindowState();

  ProjectSession* session_;
  StageListModel* model_ = nullptr;
  QListView* stage_list_ = nullptr;
  QScrollArea* centre_ = nullptr;
  StagePage* page_ = nullptr;
  QLabel* path_label_ = nullptr;
  QAction* save_action_ = nullptr;
};

}  // namespace swan::ui
