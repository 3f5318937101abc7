// A spin box for 64-bit integers. QSpinBox holds an int, which cannot show a seed up to 2^53, and
// QDoubleSpinBox would round large values through its decimal text.
#pragma once

#include <QAbstractSpinBox>
#include <QString>
#include <QValidator>
#include <QtGlobal>

namespace swan::ui {

class Int64SpinBox : public QAbstractSpinBox {
  Q_OBJECT

 public:
  explicit Int64SpinBox(QWidget* parent = nullptr);

  [[nodiscard]] qint64 Value() const { return value_; }
  // Clamps to the range; emits valueChanged when the value changes.
  void SetValue(qint64 value);

  [[nodiscard]] qint64 Minimum() const { return minimum_; }
  [[nodiscard]] qint64 Maximum() const { return maximum_; }
  // `minimum` <= `maximum`; clamps the current value.
  void SetRange(qint64 minimum, qint64 maximum);

  // Text after the number, e.g. " drones".
  [[nodiscard]] QString Suffix() const { return suffix_; }
  void SetSuffix(const QString& suffix);

  void stepBy(int steps) override;
  [[nodiscard]] QValidator::State validate(QString& input, int& pos) const override;
  void fixup(QString& input) const override;
  [[nodiscard]] QSize sizeHint() const override;
  [[nodiscard]] QSize minimumSizeHint() const override;

 Q_SIGNALS:
  void valueChanged(qint64 value);

 protected:
  [[nodiscard]] StepEnabled stepEnabled() const override;

 private:
  // Parses `text` without the suffix; false when it is not an integer.
  bool Parse(const QString& text, qint64* value) const;
  [[nodiscard]] QString TextFor(qint64 value) const;
  void UpdateText();
  void CommitText();

  qint64 value_ = 0;
  qint64 minimum_ = 0;
  qint64 maximum_ = 99;
  QString suffix_;
};

}  // namespace swan::ui
