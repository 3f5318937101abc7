// A form generated from a ParamSchema: one labelled editor per parameter, chosen by type, with
// the schema's range, unit and doc. The form only displays values and reports edits; whoever owns
// it applies them (ProjectSession::SetFromQt) and hands back any error with SetFieldError.
//
// Editors by type: kBool QCheckBox; kInt QSpinBox when the range fits an int, else Int64SpinBox;
// kDouble QDoubleSpinBox; kEnum QComboBox; kString QLineEdit, or QPlainTextEdit for long text
// (a default over 40 characters, like the prompt). Each editor's objectName is the parameter name.
#pragma once

#include <QJsonValue>
#include <QString>
#include <QWidget>
#include <nlohmann/json.hpp>
#include <vector>

#include "core/common/params.h"

class QLabel;

namespace swan::ui {

class ParamForm : public QWidget {
  Q_OBJECT

 public:
  // `values`: the group's current values (a JSON object; missing keys show the defaults).
  explicit ParamForm(ParamSchema schema, const nlohmann::json& values = nlohmann::json::object(),
                     QWidget* parent = nullptr);

  [[nodiscard]] const ParamSchema& Schema() const { return schema_; }

  // Shows `values` without emitting valueEdited.
  void SetValues(const nlohmann::json& values);

  // Shows `message` under the field (an empty message clears it).
  void SetFieldError(const QString& name, const QString& message);
  [[nodiscard]] QString FieldError(const QString& name) const;

  // The editor of parameter `name` (snake_case); nullptr if the schema has no such parameter.
  [[nodiscard]] QWidget* EditorFor(const QString& name) const;

 Q_SIGNALS:
  // The user changed parameter `name` (snake_case); `value` is a bool, number or string.
  void valueEdited(const QString& name, const QJsonValue& value);

 private:
  struct Field {
    ParamInfo info;
    QWidget* editor = nullptr;
    QLabel* error = nullptr;
  };

  QWidget* CreateEditor(const ParamInfo& info);
  void ShowValue(const Field& field, const nlohmann::json& value);
  void Emit(const ParamInfo& info, const QJsonValue& value);
  [[nodiscard]] const Field* FindField(const QString& name) const;

  ParamSchema schema_;
  std::vector<Field> fields_;
  // True while SetValues fills the editors, whose change signals are then not user edits.
  bool filling_ = false;
};

}  // namespace swan::ui
