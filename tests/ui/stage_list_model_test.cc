#include "ui/stage_list_model.h"

#include <QTemporaryDir>
#include <QtTest>

#include "app/wiring/registry.h"
#include "core/pipeline/pipeline.h"
#include "tests/ui/test_registry.h"
#include "tests/ui/ui_tests.h"
#include "ui/project_session.h"

namespace swan::ui::testing {
namespace {

QString Role(const StageListModel& model, int row, int role) {
  return model.data(model.index(row), role).toString();
}

class NullObserver : public pipeline::PipelineObserver {};

}  // namespace

class StageListModelTest : public QObject {
  Q_OBJECT

 private Q_SLOTS:
  void TheStageListShowsTheProjectEntryThenTheNineStagesInOrderWithTheirAvailability() {
    ProjectSession session(app::BuildRegistry());
    StageListModel model(&session);
    const QStringList& names = StandardStageNames();
    QCOMPARE(model.rowCount(), names.size() + 1);

    QCOMPARE(Role(model, 0, Qt::DisplayRole), QStringLiteral("Project"));
    QCOMPARE(Role(model, 0, StageListModel::kNameRole), QStringLiteral("project"));
    QVERIFY(model.data(model.index(0), StageListModel::kIsProjectRole).toBool());

    for (int i = 0; i < names.size(); ++i) {
      const int row = i + 1;
      QCOMPARE(Role(model, row, StageListModel::kNameRole), names[i]);
      const pipeline::StageDefinition* stage = session.Registry().Find(ToStdString(names[i]));
      QVERIFY(stage);
      QCOMPARE(Role(model, row, Qt::DisplayRole), ToQString(stage->title));
      QCOMPARE(Role(model, row, StageListModel::kDocRole), ToQString(stage->doc));
      QCOMPARE(model.data(model.index(row), StageListModel::kIsAvailableRole).toBool(),
               stage->IsAvailable());
      QCOMPARE(Role(model, row, StageListModel::kAvailabilityRole),
               QString::fromLatin1(stage->IsAvailable() ? StageListModel::kAvailableText
                                                        : StageListModel::kUnavailableText));
      // Without a project there is no cache to report on.
      QCOMPARE(Role(model, row, StageListModel::kCacheStatusRole), QString());
      QCOMPARE(model.RowOf(names[i]), row);
    }
    // The prompt stage has its offline backend in every build.
    QCOMPARE(Role(model, 1, StageListModel::kAvailabilityRole), QStringLiteral("available"));
  }

  void AnOpenProjectReportsEveryStageAsNotRunUntilItsArtifactIsCached() {
    QTemporaryDir dir;
    ProjectSession session(TestRegistry());
    QVERIFY(CreateSampleProject(session.Registry(), dir.path()));
    QVERIFY(session.Open(dir.path()).has_value());
    StageListModel model(&session);
    QCOMPARE(model.rowCount(), 3);
    QCOMPARE(Role(model, 1, StageListModel::kAvailabilityRole), QStringLiteral("available"));
    QCOMPARE(Role(model, 2, StageListModel::kAvailabilityRole),
             QStringLiteral("not in this build yet"));
    QCOMPARE(Role(model, 1, StageListModel::kCacheStatusRole), QStringLiteral("not run"));
    QCOMPARE(Role(model, 2, StageListModel::kCacheStatusRole), QStringLiteral("not run"));
    QCOMPARE(Role(model, 0, StageListModel::kSummaryRole), QStringLiteral("42 drones, seed 1234"));

    NullObserver observer;
    auto run = pipeline::RunPipeline(session.Registry(), *session.CurrentProject(), {}, observer);
    QVERIFY2(run.has_value(), run ? "" : run.error().message.c_str());
    QSignalSpy data_changed(&model, &QAbstractItemModel::dataChanged);
    model.RefreshCacheStatus();
    QVERIFY(data_changed.count() >= 1);
    QCOMPARE(Role(model, 1, StageListModel::kCacheStatusRole), QStringLiteral("cached"));
    QCOMPARE(Role(model, 1, StageListModel::kSummaryRole),
             QStringLiteral("available \u00b7 cached"));
    QCOMPARE(Role(model, 2, StageListModel::kCacheStatusRole), QStringLiteral("not run"));

    // A parameter edit changes alpha's cache key: it is stale at once, and stays so after the
    // debounced cache check; beta, never run, stays "not run".
    QVERIFY(session.Set(QStringLiteral("alpha.gain"), 1.5).has_value());
    QCOMPARE(Role(model, 1, StageListModel::kCacheStatusRole), QStringLiteral("stale"));
    QCOMPARE(Role(model, 1, StageListModel::kStateRole), QStringLiteral("stale"));
    model.RefreshCacheStatus();
    QCOMPARE(Role(model, 1, StageListModel::kCacheStatusRole), QStringLiteral("stale"));
    QCOMPARE(Role(model, 2, StageListModel::kCacheStatusRole), QStringLiteral("not run"));
  }
};

int RunStageListModelTests(int argc, char** argv) {
  StageListModelTest test;
  return QTest::qExec(&test, argc, argv);
}

}  // namespace swan::ui::testing

#include "stage_list_model_test.moc"
