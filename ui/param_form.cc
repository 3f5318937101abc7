#include "ui/param_form.h"

#include <QCheckBox>
#include <QComboBox>
#include <QDoubleSpinBox>
#include <QFontMetrics>
#include <QFormLayout>
#include <QLabel>
#include <QLineEdit>
#include <QPlainTextEdit>
#include <QSpinBox>
#include <QTextDocument>
#include <QVBoxLayout>
#include <algorithm>
#include <cmath>
#include <limits>
#include <utility>

#include "ui/int64_spin_box.h"
#include "ui/qt_adapter.h"

namespace swan::ui {
namespace {

// Text longer than this by default gets a multi-line editor.
constexpr std::size_t kLongTextChars = 40;
constexpr int kTextEditLines = 4;
// The range of an integer parameter without bounds: what JSON keeps exactly (2^53).
constexpr double kUnboundedInt = 9007199254740992.0;
// The range of a double parameter without bounds.
constexpr double kUnboundedDouble = 1e12;
constexpr int kMinDecimals = 2;
constexpr int kNarrowEditorWidth = 220;
constexpr int kMaxDecimals = 8;

// "repel_weight" -> "Repel weight"
QString LabelFor(const ParamInfo& info) {
  QString text = ToQString(info.name).replace(QLatin1Char('_'), QLatin1Char(' '));
  if (!text.isEmpty()) text[0] = text[0].toUpper();
  return text;
}

QString SuffixFor(const ParamInfo& info) {
  return info.unit.empty() ? QString() : QStringLiteral(" ") + ToQString(info.unit);
}

// The fewest decimals that show `value` exactly (up to kMaxDecimals).
int DecimalsFor(double value) {
  if (!std::isfinite(value)) return 0;
  for (int decimals = 0; decimals < kMaxDecimals; ++decimals) {
    const double scaled = value * std::pow(10.0, decimals);
    if (std::abs(scaled - std::round(scaled)) <= 1e-9 * std::max(1.0, std::abs(scaled))) {
      return decimals;
    }
  }
  return kMaxDecimals;
}

double NumberOr(const nlohmann::json& value, double fallback) {
  return value.is_number() ? value.get<double>() : fallback;
}

qint64 ToInt64(double value) {
  return static_cast<qint64>(std::clamp(value, -kUnboundedInt, kUnboundedInt));
}

bool FitsInt(const ParamInfo& info) {
  return info.min && info.max && *info.min >= std::numeric_limits<int>::min() &&
         *info.max <= std::numeric_limits<int>::max();
}

}  // namespace

ParamForm::ParamForm(ParamSchema schema, const nlohmann::json& values, QWidget* parent)
    : QWidget(parent), schema_(std::move(schema)) {
  auto* layout = new QFormLayout(this);
  layout->setFieldGrowthPolicy(QFormLayout::AllNonFixedFieldsGrow);
  layout->setRowWrapPolicy(QFormLayout::DontWrapRows);
  layout->setLabelAlignment(Qt::AlignLeft | Qt::AlignTop);
  if (schema_.Params().empty()) {
    auto* note = new QLabel(tr("No parameters yet."), this);
    note->setObjectName(QStringLiteral("no_parameters"));
    note->setEnabled(false);
    layout->addRow(note);
  }
  for (const ParamInfo& info : schema_.Params()) {
    auto* field_widget = new QWidget(this);
    auto* field_layout = new QVBoxLayout(field_widget);
    field_layout->setContentsMargins(0, 0, 0, 0);
    field_layout->setSpacing(2);

    QWidget* editor = CreateEditor(info);
    editor->setParent(field_widget);
    editor->setObjectName(ToQString(info.name));
    editor->setToolTip(ToQString(info.doc));
    // Text fields take the row's width; numbers, choices and switches need only their own.
    const bool wide = info.type == ParamType::kString;
    if (!wide) editor->setMinimumWidth(std::max(editor->sizeHint().width(), kNarrowEditorWidth));
    field_layout->addWidget(editor, 0, wide ? Qt::Alignment() : Qt::AlignLeft);

    QString hint_text = ToQString(info.doc);
    if (info.type == ParamType::kInt || info.type == ParamType::kDouble) {
      hint_text += QStringLiteral(" (") + ToQString(info.AllowedText()) + QStringLiteral(")");
    }
    auto* hint = new QLabel(hint_text, field_widget);
    hint->setWordWrap(true);
    hint->setForegroundRole(QPalette::PlaceholderText);
    QFont hint_font = hint->font();
    hint_font.setPointSizeF(hint_font.pointSizeF() * 0.9);
    hint->setFont(hint_font);
    field_layout->addWidget(hint);

    auto* error = new QLabel(field_widget);
    error->setObjectName(QStringLiteral("error_") + ToQString(info.name));
    error->setWordWrap(true);
    error->setTextInteractionFlags(Qt::TextSelectableByMouse);
    error->setStyleSheet(QStringLiteral("color: #c62828;"));
    error->hide();
    field_layout->addWidget(error);

    auto* label = new QLabel(LabelFor(info), this);
    label->setToolTip(ToQString(info.doc));
    label->setBuddy(editor);
    layout->addRow(label, field_widget);
    fields_.push_back(Field{info, editor, error});
  }
  SetValues(values);
}

QWidget* ParamForm::CreateEditor(const ParamInfo& info) {
  const QString name = ToQString(info.name);
  switch (info.type) {
    case ParamType::kBool: {
      auto* box = new QCheckBox;
      connect(box, &QCheckBox::toggled, this,
              [this, info](bool checked) { Emit(info, QJsonValue(checked)); });
      return box;
    }
    case ParamType::kInt: {
      if (FitsInt(info)) {
        auto* box = new QSpinBox;
        box->setRange(static_cast<int>(*info.min), static_cast<int>(*info.max));
        box->setSuffix(SuffixFor(info));
        box->setKeyboardTracking(false);
        connect(box, &QSpinBox::valueChanged, this,
                [this, info](int value) { Emit(info, QJsonValue(static_cast<qint64>(value))); });
        return box;
      }
      auto* box = new Int64SpinBox;
      box->SetRange(ToInt64(info.min.value_or(-kUnboundedInt)),
                    ToInt64(info.max.value_or(kUnboundedInt)));
      box->SetSuffix(SuffixFor(info));
      box->setKeyboardTracking(false);
      connect(box, &Int64SpinBox::valueChanged, this,
              [this, info](qint64 value) { Emit(info, QJsonValue(value)); });
      return box;
    }
    case ParamType::kDouble: {
      auto* box = new QDoubleSpinBox;
      const double low = info.min.value_or(-kUnboundedDouble);
      const double high = info.max.value_or(kUnboundedDouble);
      // Decimals first: QDoubleSpinBox rounds its range and value to them.
      const int decimals = std::clamp(std::max({DecimalsFor(NumberOr(info.default_value, 0.0)),
                                                DecimalsFor(low), DecimalsFor(high)}),
                                      kMinDecimals, kMaxDecimals);
      box->setDecimals(decimals);
      box->setRange(low, high);
      // About a hundred steps across the range, never finer than the shown decimals.
      const double step =
          std::pow(10.0, std::floor(std::log10(std::max(high - low, 1e-12) / 100.0)));
      box->setSingleStep(std::max(step, std::pow(10.0, -decimals)));
      box->setSuffix(SuffixFor(info));
      box->setKeyboardTracking(false);
      connect(box, &QDoubleSpinBox::valueChanged, this,
              [this, info](double value) { Emit(info, QJsonValue(value)); });
      return box;
    }
    case ParamType::kEnum: {
      auto* box = new QComboBox;
      for (const std::string& choice : info.choices) box->addItem(ToQString(choice));
      connect(box, &QComboBox::currentIndexChanged, this, [this, info, box](int index) {
        if (index >= 0) Emit(info, QJsonValue(box->itemText(index)));
      });
      return box;
    }
    case ParamType::kString: {
      const bool long_text =
          info.default_value.is_string() &&
          (info.default_value.get_ref<const std::string&>().size() > kLongTextChars ||
           info.default_value.get_ref<const std::string&>().find('\n') != std::string::npos);
      if (long_text) {
        auto* edit = new QPlainTextEdit;
        edit->setTabChangesFocus(true);
        const QFontMetrics metrics(edit->font());
        edit->setFixedHeight(
            metrics.lineSpacing() * kTextEditLines +
            2 * (edit->frameWidth() + static_cast<int>(edit->document()->documentMargin())));
        connect(edit, &QPlainTextEdit::textChanged, this,
                [this, info, edit] { Emit(info, QJsonValue(edit->toPlainText())); });
        return edit;
      }
      auto* edit = new QLineEdit;
      connect(edit, &QLineEdit::textChanged, this,
              [this, info](const QString& text) { Emit(info, QJsonValue(text)); });
      return edit;
    }
  }
  Q_UNREACHABLE();
  return nullptr;
}

void ParamForm::SetValues(const nlohmann::json& values) {
  filling_ = true;
  for (const Field& field : fields_) {
    const bool has_value = values.is_object() && values.contains(field.info.name);
    ShowValue(field, has_value ? values.at(field.info.name) : field.info.default_value);
  }
  filling_ = false;
}

void ParamForm::ShowValue(const Field& field, const nlohmann::json& value) {
  switch (field.info.type) {
    case ParamType::kBool:
      static_cast<QCheckBox*>(field.editor)->setChecked(value.is_boolean() && value.get<bool>());
      return;
    case ParamType::kInt:
      if (auto* box = qobject_cast<QSpinBox*>(field.editor)) {
        box->setValue(static_cast<int>(NumberOr(value, box->minimum())));
      } else {
        auto* wide = static_cast<Int64SpinBox*>(field.editor);
        wide->SetValue(value.is_number_integer() ? static_cast<qint64>(value.get<std::int64_t>())
                                                 : ToInt64(NumberOr(value, 0.0)));
      }
      return;
    case ParamType::kDouble: {
      auto* box = static_cast<QDoubleSpinBox*>(field.editor);
      const double number = NumberOr(value, box->minimum());
      const int decimals = std::min(DecimalsFor(number), kMaxDecimals);
      if (decimals > box->decimals()) {
        const double low = box->minimum();
        const double high = box->maximum();
        box->setDecimals(decimals);
        box->setRange(low, high);
      }
      box->setValue(number);
      return;
    }
    case ParamType::kEnum: {
      auto* box = static_cast<QComboBox*>(field.editor);
      box->setCurrentIndex(value.is_string() ? box->findText(ToQString(value.get<std::string>()))
                                             : -1);
      return;
    }
    case ParamType::kString: {
      const QString text = value.is_string() ? ToQString(value.get<std::string>()) : QString();
      if (auto* edit = qobject_cast<QPlainTextEdit*>(field.editor)) {
        if (edit->toPlainText() != text) edit->setPlainText(text);
      } else {
        auto* line = static_cast<QLineEdit*>(field.editor);
        if (line->text() != text) line->setText(text);
      }
      return;
    }
  }
}

void ParamForm::Emit(const ParamInfo& info, const QJsonValue& value) {
  if (filling_) return;
  Q_EMIT valueEdited(ToQString(info.name), value);
}

void ParamForm::SetFieldError(const QString& name, const QString& message) {
  const Field* field = FindField(name);
  if (!field) return;
  field->error->setText(message);
  field->error->setVisible(!message.isEmpty());
}

QString ParamForm::FieldError(const QString& name) const {
  const Field* field = FindField(name);
  return field ? field->error->text() : QString();
}

QWidget* ParamForm::EditorFor(const QString& name) const {
  const Field* field = FindField(name);
  return field ? field->editor : nullptr;
}

const ParamForm::Field* ParamForm::FindField(const QString& name) const {
  const ParamInfo* info = schema_.Find(ToStdString(name));
  if (!info) return nullptr;
  for (const Field& field : fields_) {
    if (field.info.name == info->name) return &field;
  }
  return nullptr;
}

}  // namespace swan::ui
