#include "ui/int64_spin_box.h"

#include <QFontMetrics>
#include <QLineEdit>
#include <QStyle>
#include <QStyleOptionSpinBox>
#include <algorithm>
#include <limits>

namespace swan::ui {

Int64SpinBox::Int64SpinBox(QWidget* parent) : QAbstractSpinBox(parent) {
  UpdateText();
  connect(lineEdit(), &QLineEdit::textEdited, this, [this](const QString& text) {
    qint64 parsed = 0;
    if (keyboardTracking() && Parse(text, &parsed) && parsed >= minimum_ && parsed <= maximum_ &&
        parsed != value_) {
      value_ = parsed;
      Q_EMIT valueChanged(value_);
    }
  });
  connect(this, &QAbstractSpinBox::editingFinished, this, &Int64SpinBox::CommitText);
}

void Int64SpinBox::SetValue(qint64 value) {
  const qint64 clamped = std::clamp(value, minimum_, maximum_);
  const bool changed = clamped != value_;
  value_ = clamped;
  UpdateText();
  if (changed) Q_EMIT valueChanged(value_);
}

void Int64SpinBox::SetRange(qint64 minimum, qint64 maximum) {
  minimum_ = minimum;
  maximum_ = std::max(minimum, maximum);
  updateGeometry();
  SetValue(value_);
}

void Int64SpinBox::SetSuffix(const QString& suffix) {
  suffix_ = suffix;
  UpdateText();
  updateGeometry();
}

void Int64SpinBox::stepBy(int steps) {
  // Saturating arithmetic: stepping past either end of the range stops at it.
  // The distances to the ends are computed unsigned, where they cannot overflow.
  qint64 target = value_;
  if (steps > 0) {
    const quint64 room = static_cast<quint64>(maximum_) - static_cast<quint64>(value_);
    target = room <= static_cast<quint64>(steps) ? maximum_ : value_ + steps;
  } else if (steps < 0) {
    const quint64 room = static_cast<quint64>(value_) - static_cast<quint64>(minimum_);
    const quint64 down = static_cast<quint64>(-static_cast<qint64>(steps));
    target = room <= down ? minimum_ : value_ + steps;
  }
  SetValue(target);
  selectAll();
}

QAbstractSpinBox::StepEnabled Int64SpinBox::stepEnabled() const {
  if (isReadOnly()) return StepNone;
  StepEnabled enabled = StepNone;
  if (wrapping() || value_ < maximum_) enabled |= StepUpEnabled;
  if (wrapping() || value_ > minimum_) enabled |= StepDownEnabled;
  return enabled;
}

QValidator::State Int64SpinBox::validate(QString& input, int& /*pos*/) const {
  QString text = input;
  if (!suffix_.isEmpty() && text.endsWith(suffix_)) text.chop(suffix_.size());
  text = text.trimmed();
  if (text.isEmpty() || (text == QStringLiteral("-") && minimum_ < 0)) {
    return QValidator::Intermediate;
  }
  qint64 parsed = 0;
  if (!Parse(text, &parsed)) return QValidator::Invalid;
  if (parsed >= minimum_ && parsed <= maximum_) return QValidator::Acceptable;
  // A prefix of a valid number ("1" on the way to "12" when the minimum is 10) is intermediate;
  // a number already beyond the maximum cannot become valid by typing more digits.
  if (parsed > maximum_ && parsed > 0) return QValidator::Invalid;
  if (parsed < minimum_ && parsed < 0) return QValidator::Invalid;
  return QValidator::Intermediate;
}

void Int64SpinBox::fixup(QString& input) const {
  qint64 parsed = 0;
  QString text = input;
  if (!suffix_.isEmpty() && text.endsWith(suffix_)) text.chop(suffix_.size());
  input = TextFor(Parse(text.trimmed(), &parsed) ? std::clamp(parsed, minimum_, maximum_) : value_);
}

QSize Int64SpinBox::sizeHint() const {
  ensurePolished();
  const QFontMetrics metrics(font());
  const int width = std::max(metrics.horizontalAdvance(TextFor(minimum_)),
                             metrics.horizontalAdvance(TextFor(maximum_))) +
                    metrics.horizontalAdvance(QLatin1Char(' ')) * 2;
  QStyleOptionSpinBox option;
  initStyleOption(&option);
  const QSize content(width, lineEdit()->sizeHint().height());
  return style()->sizeFromContents(QStyle::CT_SpinBox, &option, content, this);
}

QSize Int64SpinBox::minimumSizeHint() const { return sizeHint(); }

bool Int64SpinBox::Parse(const QString& text, qint64* value) const {
  QString digits = text;
  if (!suffix_.isEmpty() && digits.endsWith(suffix_)) digits.chop(suffix_.size());
  bool ok = false;
  const qint64 parsed = digits.trimmed().toLongLong(&ok);
  if (ok) *value = parsed;
  return ok;
}

QString Int64SpinBox::TextFor(qint64 value) const { return QString::number(value) + suffix_; }

void Int64SpinBox::UpdateText() {
  const QString text = TextFor(value_);
  if (lineEdit()->text() != text) lineEdit()->setText(text);
}

void Int64SpinBox::CommitText() {
  qint64 parsed = 0;
  if (Parse(lineEdit()->text(), &parsed)) {
    SetValue(parsed);
  } else {
    UpdateText();
  }
}

}  // namespace swan::ui
