// The centre panel for one stage list entry: the project settings ("project") or one stage, with
// its doc, inputs, cache status, backend choice and parameter form. Display only: edits are
// reported as dotted names ("track.repel_weight", "track.backend") for the owner to apply.
#pragma once

#include <QJsonValue>
#include <QString>
#include <QWidget>

class QComboBox;
class QLabel;

namespace swan::ui {

class ParamForm;
class ProjectSession;

class StagePage : public QWidget {
  Q_OBJECT

 public:
  // `group`: "project" or a stage name known to the session's registry. `cache_status` as the
  // stage list shows it ("cached", "not run"). `session` must outlive the page.
  StagePage(const ProjectSession* session, const QString& group, const QString& cache_status,
            QWidget* parent = nullptr);

  [[nodiscard]] const QString& Group() const { return group_; }
  [[nodiscard]] ParamForm* Form() const { return form_; }
  // nullptr on the project page.
  [[nodiscard]] QComboBox* BackendBox() const { return backend_box_; }
  // Shows `message` under the backend choice (empty clears it).
  void SetBackendError(const QString& message);

 Q_SIGNALS:
  // `dotted_name` is "<group>.<parameter>" or "<stage>.backend".
  void valueEdited(const QString& dotted_name, const QJsonValue& value);

 private:
  QString group_;
  ParamForm* form_ = nullptr;
  QComboBox* backend_box_ = nullptr;
  QLabel* backend_error_ = nullptr;
};

}  // namespace swan::ui
