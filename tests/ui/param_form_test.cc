#include "ui/param_form.h"

#include <QCheckBox>
#include <QComboBox>
#include <QDoubleSpinBox>
#include <QLabel>
#include <QLineEdit>
#include <QPlainTextEdit>
#include <QSignalSpy>
#include <QSpinBox>
#include <QtTest>
#include <cstdint>
#include <string>

#include "core/common/params.h"
#include "tests/ui/ui_tests.h"
#include "ui/int64_spin_box.h"

namespace swan::ui::testing {
namespace {

enum class Flow { kDis, kPyrLk, kRlof };

struct FormParams {
  bool smooth = true;
  int horizon_frames = 4;
  double repel_weight = 0.37406;
  std::string label = "whale";
  Flow flow = Flow::kDis;
  std::int64_t big_seed = 5;
};

constexpr std::int64_t kBigMax = std::int64_t{1} << 40;

const ParamTable<FormParams>& FormParamTable() {
  static const auto table =
      ParamTable<FormParams>("test")
          .Bool("smooth", &FormParams::smooth, "Smooth the result")
          .Int("horizon_frames", &FormParams::horizon_frames, "frames", 2, 16, "Look-ahead")
          .Double("repel_weight", &FormParams::repel_weight, "m", 0.0, 10.0, "Repulsion weight")
          .String("label", &FormParams::label, "A short name")
          .Enum("flow", &FormParams::flow,
                {{Flow::kDis, "dis"}, {Flow::kPyrLk, "pyrlk"}, {Flow::kRlof, "rlof"}},
                "Optical flow estimator")
          .Int("big_seed", &FormParams::big_seed, "", std::int64_t{0}, kBigMax, "A wide integer");
  return table;
}

template <typename W>
W* Editor(const ParamForm& form, const char* name) {
  return qobject_cast<W*>(form.EditorFor(QString::fromLatin1(name)));
}

}  // namespace

class ParamFormTest : public QObject {
  Q_OBJECT

 private Q_SLOTS:
  void TheFormCreatesTheRightEditorForEachTypeWithRangesUnitsAndDocs() {
    ParamForm form(FormParamTable().Schema(), FormParamTable().ToJson(FormParams{}));

    auto* smooth = Editor<QCheckBox>(form, "smooth");
    QVERIFY(smooth);
    QVERIFY(smooth->isChecked());
    QCOMPARE(smooth->toolTip(), QStringLiteral("Smooth the result"));

    auto* horizon = Editor<QSpinBox>(form, "horizon_frames");
    QVERIFY(horizon);
    QCOMPARE(horizon->minimum(), 2);
    QCOMPARE(horizon->maximum(), 16);
    QCOMPARE(horizon->value(), 4);
    QCOMPARE(horizon->suffix(), QStringLiteral(" frames"));
    QCOMPARE(horizon->toolTip(), QStringLiteral("Look-ahead"));

    auto* weight = Editor<QDoubleSpinBox>(form, "repel_weight");
    QVERIFY(weight);
    QCOMPARE(weight->minimum(), 0.0);
    QCOMPARE(weight->maximum(), 10.0);
    QVERIFY(weight->decimals() >= 5);  // shows the default exactly
    QCOMPARE(weight->value(), 0.37406);
    QCOMPARE(weight->suffix(), QStringLiteral(" m"));

    auto* label = Editor<QLineEdit>(form, "label");
    QVERIFY(label);
    QCOMPARE(label->text(), QStringLiteral("whale"));

    auto* flow = Editor<QComboBox>(form, "flow");
    QVERIFY(flow);
    QCOMPARE(flow->count(), 3);
    QCOMPARE(flow->itemText(1), QStringLiteral("pyrlk"));
    QCOMPARE(flow->currentText(), QStringLiteral("dis"));

    // A range beyond an int gets the 64-bit spin box.
    auto* big = Editor<Int64SpinBox>(form, "big_seed");
    QVERIFY(big);
    QCOMPARE(big->Minimum(), qint64{0});
    QCOMPARE(big->Maximum(), kBigMax);
    QCOMPARE(big->Value(), qint64{5});

    QVERIFY(form.EditorFor(QStringLiteral("no_such_field")) == nullptr);
    // Kebab-case names find the same editor, as on the command line.
    QCOMPARE(form.EditorFor(QStringLiteral("horizon-frames")), horizon);
  }

  void EachEditorEmitsItsEditsWithTheParameterNameAndATypedValue() {
    ParamForm form(FormParamTable().Schema(), FormParamTable().ToJson(FormParams{}));
    QSignalSpy spy(&form, &ParamForm::valueEdited);
    auto last = [&spy] { return spy.takeLast(); };

    Editor<QCheckBox>(form, "smooth")->setChecked(false);
    QCOMPARE(spy.count(), 1);
    QList<QVariant> args = last();
    QCOMPARE(args.at(0).toString(), QStringLiteral("smooth"));
    QCOMPARE(args.at(1).value<QJsonValue>(), QJsonValue(false));

    Editor<QSpinBox>(form, "horizon_frames")->setValue(7);
    args = last();
    QCOMPARE(args.at(0).toString(), QStringLiteral("horizon_frames"));
    QCOMPARE(args.at(1).value<QJsonValue>().toInteger(), qint64{7});

    Editor<QDoubleSpinBox>(form, "repel_weight")->setValue(2.5);
    args = last();
    QCOMPARE(args.at(0).toString(), QStringLiteral("repel_weight"));
    QCOMPARE(args.at(1).value<QJsonValue>().toDouble(), 2.5);

    Editor<QLineEdit>(form, "label")->setText(QStringLiteral("orca"));
    args = last();
    QCOMPARE(args.at(0).toString(), QStringLiteral("label"));
    QCOMPARE(args.at(1).value<QJsonValue>().toString(), QStringLiteral("orca"));

    Editor<QComboBox>(form, "flow")->setCurrentIndex(2);
    args = last();
    QCOMPARE(args.at(0).toString(), QStringLiteral("flow"));
    QCOMPARE(args.at(1).value<QJsonValue>().toString(), QStringLiteral("rlof"));

    Editor<Int64SpinBox>(form, "big_seed")->SetValue(kBigMax - 1);
    args = last();
    QCOMPARE(args.at(0).toString(), QStringLiteral("big_seed"));
    QCOMPARE(args.at(1).value<QJsonValue>().toInteger(), kBigMax - 1);
    QCOMPARE(spy.count(), 0);
  }

  void ShowingNewValuesUpdatesTheEditorsWithoutReportingEdits() {
    ParamForm form(FormParamTable().Schema());
    QSignalSpy spy(&form, &ParamForm::valueEdited);
    FormParams values;
    values.smooth = false;
    values.horizon_frames = 9;
    values.label = "orca";
    values.flow = Flow::kPyrLk;
    values.big_seed = kBigMax;
    form.SetValues(FormParamTable().ToJson(values));
    QCOMPARE(spy.count(), 0);
    QVERIFY(!Editor<QCheckBox>(form, "smooth")->isChecked());
    QCOMPARE(Editor<QSpinBox>(form, "horizon_frames")->value(), 9);
    QCOMPARE(Editor<QLineEdit>(form, "label")->text(), QStringLiteral("orca"));
    QCOMPARE(Editor<QComboBox>(form, "flow")->currentText(), QStringLiteral("pyrlk"));
    QCOMPARE(Editor<Int64SpinBox>(form, "big_seed")->Value(), kBigMax);
  }

  void AFieldErrorIsShownUnderItsFieldAndCanBeCleared() {
    ParamForm form(FormParamTable().Schema());
    form.show();
    const QString message = QStringLiteral("test.horizon_frames = 1 is out of range");
    form.SetFieldError(QStringLiteral("horizon_frames"), message);
    QCOMPARE(form.FieldError(QStringLiteral("horizon_frames")), message);
    auto* label = form.findChild<QLabel*>(QStringLiteral("error_horizon_frames"));
    QVERIFY(label);
    QVERIFY(label->isVisible());
    form.SetFieldError(QStringLiteral("horizon_frames"), QString());
    QVERIFY(!label->isVisible());
    QVERIFY(form.FieldError(QStringLiteral("smooth")).isEmpty());
  }

  void LongTextGetsAMultiLineEditorAndAnEmptySchemaSaysItHasNoParameters() {
    ParamForm project(pipeline::ProjectSettingsTable().Schema(),
                      pipeline::ProjectSettingsTable().ToJson(pipeline::ProjectSettings{}));
    auto* prompt = Editor<QPlainTextEdit>(project, "prompt");
    QVERIFY(prompt);
    QCOMPARE(prompt->toPlainText(), QString::fromUtf8(pipeline::kDefaultPrompt));

    ParamForm empty{ParamSchema("nothing", {})};
    QVERIFY(empty.findChild<QLabel*>(QStringLiteral("no_parameters")) != nullptr);
  }
};

int RunParamFormTests(int argc, char** argv) {
  ParamFormTest test;
  return QTest::qExec(&test, argc, argv);
}

}  // namespace swan::ui::testing

#include "param_form_test.moc"
