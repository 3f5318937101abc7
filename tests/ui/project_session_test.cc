#include "ui/project_session.h"

#include <QDir>
#include <QSignalSpy>
#include <QTemporaryDir>
#include <QtTest>
#include <fstream>
#include <nlohmann/json.hpp>

#include "app/wiring/registry.h"
#include "tests/ui/ui_tests.h"

namespace swan::ui::testing {

class ProjectSessionTest : public QObject {
  Q_OBJECT

 private Q_SLOTS:
  void OpeningAFolderWithoutProjectJsonGivesAnErrorMentioningProjectJson() {
    QTemporaryDir dir;
    QVERIFY(dir.isValid());
    ProjectSession session(app::BuildRegistry());
    QSignalSpy replaced(&session, &ProjectSession::projectReplaced);
    auto opened = session.Open(dir.path());
    QVERIFY(!opened.has_value());
    QVERIFY2(ErrorText(opened.error()).contains(QStringLiteral("project.json")),
             opened.error().message.c_str());
    QVERIFY(!session.HasProject());
    QCOMPARE(replaced.count(), 0);
  }

  void OpeningAProjectLoadsItsSettings() {
    QTemporaryDir dir;
    ProjectSession session(app::BuildRegistry());
    QVERIFY(CreateSampleProject(session.Registry(), dir.path()));
    QSignalSpy replaced(&session, &ProjectSession::projectReplaced);
    QVERIFY(session.Open(dir.path()).has_value());
    QCOMPARE(replaced.count(), 1);
    QVERIFY(session.HasProject());
    QVERIFY(!session.IsModified());
    QCOMPARE(session.ProjectDir(), QDir::cleanPath(dir.path()));
    QCOMPARE(session.ProjectName(), QDir(dir.path()).dirName());
    const nlohmann::json values = session.ValuesFor("project");
    QCOMPARE(values.at("seed").get<std::int64_t>(), SampleSettings().seed);
    QCOMPARE(values.at("drones").get<int>(), SampleSettings().drones);
    QCOMPARE(values.at("prompt").get<std::string>(), SampleSettings().prompt);
  }

  void AnOutOfRangeValueIsRejectedWithAMessageNamingTheFieldAndChangesNothing() {
    QTemporaryDir dir;
    ProjectSession session(app::BuildRegistry());
    QVERIFY(CreateSampleProject(session.Registry(), dir.path()));
    QVERIFY(session.Open(dir.path()).has_value());
    QSignalSpy changed(&session, &ProjectSession::valueChanged);

    auto drones = session.Set(QStringLiteral("project.drones"), 0);
    QVERIFY(!drones.has_value());
    QCOMPARE(drones.error().code, ErrorCode::kInvalidParams);
    QVERIFY2(ErrorText(drones.error()).contains(QStringLiteral("project.drones")),
             drones.error().message.c_str());

    auto seed = session.Set(QStringLiteral("project.seed"), -1);
    QVERIFY(!seed.has_value());
    QVERIFY2(ErrorText(seed.error()).contains(QStringLiteral("seed")),
             seed.error().message.c_str());

    auto unknown = session.Set(QStringLiteral("project.speed"), 3);
    QVERIFY(!unknown.has_value());
    QVERIFY2(ErrorText(unknown.error()).contains(QStringLiteral("speed")),
             unknown.error().message.c_str());

    QCOMPARE(session.CurrentProject()->Settings().drones, SampleSettings().drones);
    QCOMPARE(session.CurrentProject()->Settings().seed, SampleSettings().seed);
    QVERIFY(!session.IsModified());
    QCOMPARE(changed.count(), 0);
  }

  void AnAcceptedValueMarksTheProjectModifiedAndSaveClearsIt() {
    QTemporaryDir dir;
    ProjectSession session(app::BuildRegistry());
    QVERIFY(CreateSampleProject(session.Registry(), dir.path()));
    QVERIFY(session.Open(dir.path()).has_value());
    QSignalSpy modified(&session, &ProjectSession::modifiedChanged);
    QSignalSpy changed(&session, &ProjectSession::valueChanged);

    QVERIFY(
        session.SetFromQt(QStringLiteral("project.drones"), QJsonValue(qint64{64})).has_value());
    QCOMPARE(session.CurrentProject()->Settings().drones, 64);
    QVERIFY(session.IsModified());
    QCOMPARE(changed.count(), 1);
    QCOMPARE(changed.at(0).at(0).toString(), QStringLiteral("project.drones"));
    QCOMPARE(modified.count(), 1);

    // Setting the same value again is not a change.
    QVERIFY(session.Set(QStringLiteral("project.drones"), 64).has_value());
    QCOMPARE(changed.count(), 1);

    QVERIFY(session.Save().has_value());
    QVERIFY(!session.IsModified());
    std::ifstream file(ToPath(QDir(dir.path()).filePath(QStringLiteral("project.json"))));
    const nlohmann::json saved = nlohmann::json::parse(file);
    QCOMPARE(saved.at("project").at("drones").get<int>(), 64);
  }

  void CreatingAProjectWhereOneExistsFailsAndKeepsNothingOpen() {
    QTemporaryDir dir;
    ProjectSession session(app::BuildRegistry());
    QVERIFY(session.Create(dir.path()).has_value());
    QVERIFY(session.HasProject());
    QCOMPARE(session.CurrentProject()->Settings().drones, pipeline::ProjectSettings{}.drones);
    session.Close();
    QVERIFY(!session.HasProject());
    auto again = session.Create(dir.path());
    QVERIFY(!again.has_value());
    QVERIFY2(ErrorText(again.error()).contains(QStringLiteral("already exists")),
             again.error().message.c_str());
    QVERIFY(!session.HasProject());
  }
};

int RunProjectSessionTests(int argc, char** argv) {
  ProjectSessionTest test;
  return QTest::qExec(&test, argc, argv);
}

}  // namespace swan::ui::testing

#include "project_session_test.moc"
