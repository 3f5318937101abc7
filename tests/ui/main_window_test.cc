#include "ui/main_window.h"

#include <QAction>
#include <QComboBox>
#include <QDir>
#include <QLabel>
#include <QListView>
#include <QMessageBox>
#include <QPlainTextEdit>
#include <QPushButton>
#include <QSpinBox>
#include <QStatusBar>
#include <QTemporaryDir>
#include <QTimer>
#include <QtTest>
#include <cstdint>
#include <fstream>
#include <nlohmann/json.hpp>

#include "app/wiring/registry.h"
#include "tests/ui/test_registry.h"
#include "tests/ui/ui_tests.h"
#include "ui/int64_spin_box.h"
#include "ui/param_form.h"
#include "ui/project_session.h"
#include "ui/stage_list_model.h"
#include "ui/stage_page.h"

namespace swan::ui::testing {
namespace {

// Beyond 32 bits, to catch an int spin box.
constexpr std::int64_t kNewSeed = 987654321012;

// Answers the next modal message box with `button` once it is open; sets *seen when it found one.
void AnswerNextMessageBox(QMessageBox::StandardButton button, bool* seen) {
  QTimer::singleShot(0, [button, seen] {
    auto* box = qobject_cast<QMessageBox*>(QApplication::activeModalWidget());
    if (!box) return;
    *seen = true;
    box->button(button)->click();
  });
}

nlohmann::json ReadJson(const QString& path) {
  std::ifstream file(ToPath(path));
  return nlohmann::json::parse(file, nullptr, /*allow_exceptions=*/false);
}

}  // namespace

class MainWindowTest : public QObject {
  Q_OBJECT

 private Q_SLOTS:
  void WithoutAProjectTheWindowListsTheStagesAndShowsTheWelcomePage() {
    ProjectSession session(app::BuildRegistry());
    MainWindow window(&session);
    window.show();
    QVERIFY(QTest::qWaitForWindowExposed(&window));
    QCOMPARE(window.windowTitle(), QStringLiteral("SWAN Studio"));
    QVERIFY(window.CurrentPage() == nullptr);
    QVERIFY(!window.SaveAction()->isEnabled());
    QCOMPARE(window.StageList()->model()->rowCount(), StandardStageNames().size() + 1);
    QVERIFY(window.findChild<QWidget*>(QStringLiteral("welcome")) != nullptr);
    auto* path = window.findChild<QLabel*>(QStringLiteral("project_path"));
    QVERIFY(path);
    QCOMPARE(path->text(), QStringLiteral("No project open"));
  }

  void OpeningAProjectShowsItsPromptSeedAndDronesInTheForm() {
    QTemporaryDir dir;
    ProjectSession session(app::BuildRegistry());
    QVERIFY(CreateSampleProject(session.Registry(), dir.path()));
    MainWindow window(&session);
    window.show();
    QVERIFY(QTest::qWaitForWindowExposed(&window));
    QVERIFY(window.OpenProject(dir.path()));

    StagePage* page = window.CurrentPage();
    QVERIFY(page);
    QCOMPARE(page->Group(), QStringLiteral("project"));
    QCOMPARE(window.StageList()->currentIndex().row(), 0);
    ParamForm* form = page->Form();
    QVERIFY(form->isEnabled());
    auto* prompt = qobject_cast<QPlainTextEdit*>(form->EditorFor(QStringLiteral("prompt")));
    auto* seed = qobject_cast<Int64SpinBox*>(form->EditorFor(QStringLiteral("seed")));
    auto* drones = qobject_cast<QSpinBox*>(form->EditorFor(QStringLiteral("drones")));
    QVERIFY(prompt && seed && drones);
    QCOMPARE(prompt->toPlainText(), ToQString(SampleSettings().prompt));
    QCOMPARE(seed->Value(), SampleSettings().seed);
    QCOMPARE(seed->Maximum(), std::int64_t{1} << 53);
    QCOMPARE(drones->value(), SampleSettings().drones);
    QCOMPARE(drones->maximum(), 10000);

    const QString name = QDir(dir.path()).dirName();
    QVERIFY2(window.windowTitle().contains(name), qPrintable(window.windowTitle()));
    QVERIFY(!window.isWindowModified());
    QVERIFY(window.SaveAction()->isEnabled());
    auto* path = window.findChild<QLabel*>(QStringLiteral("project_path"));
    QVERIFY(path->text().contains(QDir::cleanPath(dir.path())));
  }

  void EditingTheSeedSpinBoxUpdatesTheProjectMarksItUnsavedAndSaveWritesIt() {
    QTemporaryDir dir;
    ProjectSession session(app::BuildRegistry());
    QVERIFY(CreateSampleProject(session.Registry(), dir.path()));
    QVERIFY(session.Open(dir.path()).has_value());
    MainWindow window(&session);
    window.show();
    QVERIFY(QTest::qWaitForWindowExposed(&window));
    window.SelectEntry(QStringLiteral("project"));
    auto* seed = qobject_cast<Int64SpinBox*>(
        window.CurrentPage()->Form()->EditorFor(QStringLiteral("seed")));
    QVERIFY(seed);

    // Type the new seed as a user would, and confirm with Return.
    seed->setFocus();
    seed->selectAll();
    QTest::keyClicks(seed, QString::number(kNewSeed));
    QTest::keyClick(seed, Qt::Key_Return);

    QCOMPARE(seed->Value(), kNewSeed);
    QCOMPARE(session.CurrentProject()->Settings().seed, kNewSeed);
    QVERIFY(session.IsModified());
    QVERIFY(window.isWindowModified());
    QVERIFY(window.windowTitle().contains(QStringLiteral("[*]")));
    QVERIFY(window.CurrentPage()->Form()->FieldError(QStringLiteral("seed")).isEmpty());

    window.SaveAction()->trigger();
    QVERIFY(!session.IsModified());
    QVERIFY(!window.isWindowModified());
    const nlohmann::json saved =
        ReadJson(QDir(dir.path()).filePath(QStringLiteral("project.json")));
    QVERIFY(saved.is_object());
    QVERIFY(saved.at("project").at("seed").is_number_integer());
    QCOMPARE(saved.at("project").at("seed").get<std::int64_t>(), kNewSeed);
    QCOMPARE(saved.at("project").at("drones").get<int>(), SampleSettings().drones);
  }

  void AnOutOfRangeEditIsShownInlineUnderItsFieldAndNotApplied() {
    QTemporaryDir dir;
    ProjectSession session(app::BuildRegistry());
    QVERIFY(CreateSampleProject(session.Registry(), dir.path()));
    QVERIFY(session.Open(dir.path()).has_value());
    MainWindow window(&session);
    window.show();
    QVERIFY(QTest::qWaitForWindowExposed(&window));
    ParamForm* form = window.CurrentPage()->Form();

    // The spin box clamps what a user types, so send the value the way any editor could.
    Q_EMIT form->valueEdited(QStringLiteral("drones"), QJsonValue(qint64{0}));
    const QString error = form->FieldError(QStringLiteral("drones"));
    QVERIFY2(error.contains(QStringLiteral("project.drones")), qPrintable(error));
    QVERIFY(form->findChild<QLabel*>(QStringLiteral("error_drones"))->isVisible());
    QCOMPARE(session.CurrentProject()->Settings().drones, SampleSettings().drones);
    QVERIFY(!window.isWindowModified());

    // A valid edit clears the message.
    Q_EMIT form->valueEdited(QStringLiteral("drones"), QJsonValue(qint64{50}));
    QVERIFY(form->FieldError(QStringLiteral("drones")).isEmpty());
    QCOMPARE(session.CurrentProject()->Settings().drones, 50);
    QVERIFY(window.isWindowModified());
  }

  void ClosingWithUnsavedChangesAsksAndCancelKeepsTheWindowOpen() {
    QTemporaryDir dir;
    ProjectSession session(app::BuildRegistry());
    QVERIFY(CreateSampleProject(session.Registry(), dir.path()));
    QVERIFY(session.Open(dir.path()).has_value());
    MainWindow window(&session);
    window.show();
    QVERIFY(QTest::qWaitForWindowExposed(&window));
    QVERIFY(session.Set(QStringLiteral("project.drones"), 77).has_value());

    bool asked = false;
    AnswerNextMessageBox(QMessageBox::Cancel, &asked);
    QVERIFY(!window.close());
    QVERIFY(asked);
    QVERIFY(window.isVisible());
    QVERIFY(session.IsModified());

    asked = false;
    AnswerNextMessageBox(QMessageBox::Discard, &asked);
    QVERIFY(window.close());
    QVERIFY(asked);
    // Discarding leaves project.json as it was.
    const nlohmann::json saved =
        ReadJson(QDir(dir.path()).filePath(QStringLiteral("project.json")));
    QCOMPARE(saved.at("project").at("drones").get<int>(), SampleSettings().drones);
  }

  void ClosingWithoutUnsavedChangesDoesNotAsk() {
    ProjectSession session(app::BuildRegistry());
    MainWindow window(&session);
    window.show();
    QVERIFY(QTest::qWaitForWindowExposed(&window));
    bool asked = false;
    AnswerNextMessageBox(QMessageBox::Cancel, &asked);
    QVERIFY(window.close());
    QCoreApplication::processEvents();
    QVERIFY(!asked);
  }

  void AStageWithoutABackendShowsItsDocAndADisabledBackendChoiceWithANote() {
    QTemporaryDir dir;
    ProjectSession session(app::BuildRegistry());
    QVERIFY(CreateSampleProject(session.Registry(), dir.path()));
    QVERIFY(session.Open(dir.path()).has_value());
    MainWindow window(&session);
    window.show();
    QVERIFY(QTest::qWaitForWindowExposed(&window));

    const int row = window.Model()->RowOf(QStringLiteral("track"));
    QCOMPARE(row, 4);
    window.StageList()->setCurrentIndex(window.Model()->index(row));
    StagePage* page = window.CurrentPage();
    QVERIFY(page);
    QCOMPARE(page->Group(), QStringLiteral("track"));
    const pipeline::StageDefinition* track = session.Registry().Find("track");
    auto* doc = page->findChild<QLabel*>(QStringLiteral("stage_doc"));
    QVERIFY(doc);
    QCOMPARE(doc->text(), ToQString(track->doc));
    if (!track->IsAvailable()) {
      QVERIFY(page->BackendBox());
      QVERIFY(!page->BackendBox()->isEnabled());
      auto* note = page->findChild<QLabel*>(QStringLiteral("backend_note"));
      QVERIFY(note);
      QVERIFY(note->isVisible());
      QVERIFY(note->text().contains(QStringLiteral("no backend")));
    }
  }

  void StageParametersAndBackendsFromTheRegistryAppearWithoutUiChanges() {
    QTemporaryDir dir;
    ProjectSession session(TestRegistry());
    QVERIFY(CreateSampleProject(session.Registry(), dir.path()));
    QVERIFY(session.Open(dir.path()).has_value());
    MainWindow window(&session);
    window.show();
    QVERIFY(QTest::qWaitForWindowExposed(&window));
    window.SelectEntry(QStringLiteral("alpha"));
    StagePage* page = window.CurrentPage();
    QVERIFY(page);

    QComboBox* backend = page->BackendBox();
    QVERIFY(backend->isEnabled());
    QCOMPARE(backend->count(), 2);
    QCOMPARE(backend->currentText(), QStringLiteral("fast"));
    backend->setCurrentIndex(1);
    QCOMPARE(session.CurrentProject()->Stage("alpha").backend, std::string("exact"));

    auto* passes = qobject_cast<QSpinBox*>(page->Form()->EditorFor(QStringLiteral("passes")));
    QVERIFY(passes);
    QCOMPARE(passes->maximum(), 9);
    passes->setValue(6);
    QCOMPARE(session.CurrentProject()->Stage("alpha").params.at("passes").get<int>(), 6);
    QVERIFY(window.isWindowModified());
  }
};

int RunMainWindowTests(int argc, char** argv) {
  MainWindowTest test;
  return QTest::qExec(&test, argc, argv);
}

}  // namespace swan::ui::testing

#include "main_window_test.moc"
