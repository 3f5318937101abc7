// The prompt panel: what an artist sets before a preview (the prompt, the reference video's
// source — the studio from the prompt, a named studio clip or an imported video file — the number
// of drones, the vehicle preset and the seed) and the workflow's buttons: Preview (Ctrl+Return),
// Run safety filter, Export... and Cancel (Esc).
//
// Every edit goes to the ProjectSession (project.prompt, project.drones, project.seed,
// plan.vehicle_preset, the video group), so the same validation as project.json and the CLI
// applies; a rejected value shows the session's message under the panel and changes nothing.
// The panel follows the session (an edit elsewhere, another project) without echoing edits.
#pragma once

#include <QString>
#include <QWidget>

class QComboBox;
class QLabel;
class QPlainTextEdit;
class QPushButton;
class QSpinBox;

namespace swan::ui {

class Int64SpinBox;
class ProjectSession;

class PromptPanel : public QWidget {
  Q_OBJECT

 public:
  // `session` must outlive the panel.
  explicit PromptPanel(ProjectSession* session, QWidget* parent = nullptr);

  [[nodiscard]] QPlainTextEdit* PromptEdit() const { return prompt_; }
  [[nodiscard]] QComboBox* ClipBox() const { return clip_; }
  [[nodiscard]] QSpinBox* DronesBox() const { return drones_; }
  [[nodiscard]] QComboBox* PresetBox() const { return preset_; }
  [[nodiscard]] Int64SpinBox* SeedBox() const { return seed_; }
  [[nodiscard]] QPushButton* PreviewButton() const { return preview_; }
  [[nodiscard]] QPushButton* SafetyButton() const { return safety_; }
  [[nodiscard]] QPushButton* ExportButton() const { return export_; }
  [[nodiscard]] QPushButton* CancelButton() const { return cancel_; }
  [[nodiscard]] QPushButton* ImportButton() const { return import_; }
  // The last edit's error ("" when it was accepted).
  [[nodiscard]] QString ErrorText() const;
  [[nodiscard]] QLabel* SourceLabel() const { return source_label_; }

  // Enables the run buttons (idle) or the cancel button (a run in progress).
  void SetRunning(bool running);
  // Imports `file` as the reference video (what the Import button does after its dialog).
  void ImportVideo(const QString& file);

 Q_SIGNALS:
  void previewRequested();
  void safetyRequested();
  void exportRequested();
  void cancelRequested();

 private:
  void Reload();
  void Apply(const QString& dotted_name, const QJsonValue& value);
  void ShowResult(const QString& message);
  void ChooseVideoFile();
  void OnClipChosen(int index);

  ProjectSession* session_;
  QPlainTextEdit* prompt_ = nullptr;
  QComboBox* clip_ = nullptr;
  QPushButton* import_ = nullptr;
  QLabel* source_label_ = nullptr;
  QSpinBox* drones_ = nullptr;
  QComboBox* preset_ = nullptr;
  Int64SpinBox* seed_ = nullptr;
  QPushButton* preview_ = nullptr;
  QPushButton* safety_ = nullptr;
  QPushButton* export_ = nullptr;
  QPushButton* cancel_ = nullptr;
  QLabel* error_ = nullptr;
  // True while Reload fills the editors, whose change signals are then not user edits.
  bool filling_ = false;
};

}  // namespace swan::ui
