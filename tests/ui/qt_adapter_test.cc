#include "ui/qt_adapter.h"

#include <QJsonValue>
#include <QtTest>
#include <cstdint>
#include <nlohmann/json.hpp>

#include "core/common/params.h"
#include "tests/ui/ui_tests.h"
#include "ui/int64_spin_box.h"

namespace swan::ui::testing {
namespace {

constexpr std::int64_t kTwoTo53 = std::int64_t{1} << 53;

ParamInfo IntInfo() {
  ParamInfo info;
  info.name = "count";
  info.type = ParamType::kInt;
  info.min = 0;
  info.max = 100;
  return info;
}

}  // namespace

class QtAdapterTest : public QObject {
  Q_OBJECT

 private Q_SLOTS:
  void LargeIntegersSurviveTheRoundTripExactly() {
    const QJsonValue qt = ToQJsonValue(nlohmann::json(kTwoTo53));
    QCOMPARE(qt.toInteger(), kTwoTo53);
    ParamInfo seed = IntInfo();
    seed.max = static_cast<double>(kTwoTo53);
    auto back = FromQJsonValue(qt, seed, "project");
    QVERIFY(back.has_value());
    QVERIFY(back->is_number_integer());
    QCOMPARE(back->get<std::int64_t>(), kTwoTo53);
  }

  void AnIntegralDoubleBecomesAnIntegerAndAFractionIsRejectedNamingTheField() {
    auto three = FromQJsonValue(QJsonValue(3.0), IntInfo(), "group");
    QVERIFY(three.has_value());
    QVERIFY(three->is_number_integer());
    QCOMPARE(three->get<int>(), 3);
    auto fraction = FromQJsonValue(QJsonValue(2.5), IntInfo(), "group");
    QVERIFY(!fraction.has_value());
    QCOMPARE(fraction.error().code, ErrorCode::kInvalidParams);
    QVERIFY2(fraction.error().message.find("group.count") != std::string::npos,
             fraction.error().message.c_str());
  }

  void TextIsRejectedForANumberAndNumbersBecomeDoublesForADouble() {
    ParamInfo weight = IntInfo();
    weight.type = ParamType::kDouble;
    QVERIFY(!FromQJsonValue(QJsonValue(QStringLiteral("0.4")), weight, "g").has_value());
    auto one = FromQJsonValue(QJsonValue(qint64{1}), weight, "g");
    QVERIFY(one.has_value());
    QVERIFY(one->is_number_float());
    QCOMPARE(one->get<double>(), 1.0);
  }

  void ObjectsArraysAndStringsConvertToQt() {
    const nlohmann::json value = {{"name", "whale"}, {"sizes", {1, 2.5}}, {"on", true}};
    const QJsonValue qt = ToQJsonValue(value);
    QVERIFY(qt.isObject());
    QCOMPARE(qt[QStringLiteral("name")].toString(), QStringLiteral("whale"));
    QCOMPARE(qt[QStringLiteral("sizes")].toArray().size(), 2);
    QCOMPARE(qt[QStringLiteral("sizes")][1].toDouble(), 2.5);
    QCOMPARE(qt[QStringLiteral("on")].toBool(), true);
  }

  void PathsAndTextKeepNonAsciiCharacters() {
    const QString name = QStringLiteral("baleine-\u00e9t\u00e9");
    QCOMPARE(PathToQString(ToPath(name)), name);
    QCOMPARE(ToQString(ToStdString(name)), name);
  }

  void Int64SpinBoxKeepsValuesBeyondThirtyTwoBitsAndClampsToItsRange() {
    Int64SpinBox box;
    box.SetRange(0, kTwoTo53);
    QSignalSpy spy(&box, &Int64SpinBox::valueChanged);
    box.SetValue(kTwoTo53 - 1);
    QCOMPARE(box.Value(), kTwoTo53 - 1);
    QCOMPARE(spy.count(), 1);
    box.stepBy(5);
    QCOMPARE(box.Value(), kTwoTo53);
    box.SetValue(-7);
    QCOMPARE(box.Value(), qint64{0});
    box.stepBy(-3);
    QCOMPARE(box.Value(), qint64{0});

    QString too_big = QString::number(kTwoTo53 + 1);
    int pos = 0;
    QCOMPARE(box.validate(too_big, pos), QValidator::Invalid);
    QString fine = QString::number(kTwoTo53);
    QCOMPARE(box.validate(fine, pos), QValidator::Acceptable);
    QString letters = QStringLiteral("12a");
    QCOMPARE(box.validate(letters, pos), QValidator::Invalid);
  }
};

int RunQtAdapterTests(int argc, char** argv) {
  QtAdapterTest test;
  return QTest::qExec(&test, argc, argv);
}

}  // namespace swan::ui::testing

#include "qt_adapter_test.moc"
