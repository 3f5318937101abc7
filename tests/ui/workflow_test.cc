// The authoring workflow end to end in the real window over the real core and stages (issue 28):
// type a prompt -> Preview -> the 3D view shows the formation (a grab of the widget against
// `swan render` of the same show, time and camera) -> scrub -> change a tracker parameter (its
// stage and the ones after it turn stale at once) -> Cancel mid-stage (the earlier artifacts stay
// as they were) -> Preview again (exactly track and plan recompute) -> Run safety filter (the
// certificate's pass is shown) -> Export (the same files as `swan export`). Also: a stage that
// fails shows its message and leaves the window usable; a new user's default project.
//
// The project is small (a 12-frame 320x180 studio clip, 40 drones) so the whole run stays under
// a minute or two on two cores. Screenshots of each step are written to the build tree, and with
// SWAN_UPDATE_SNAPSHOTS=1 into tests/data/ui/ (look at them before committing).
#include <QAction>
#include <QApplication>
#include <QCheckBox>
#include <QComboBox>
#include <QDir>
#include <QDirIterator>
#include <QDoubleSpinBox>
#include <QElapsedTimer>
#include <QFile>
#include <QLabel>
#include <QListView>
#include <QListWidget>
#include <QMessageBox>
#include <QPlainTextEdit>
#include <QProcess>
#include <QPushButton>
#include <QSettings>
#include <QSignalSpy>
#include <QSplitter>
#include <QTemporaryDir>
#include <QTimer>
#include <QtTest>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <map>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include "app/wiring/registry.h"
#include "core/pipeline/project_settings.h"
#include "tests/support/image_compare.h"
#include "tests/ui/ui_tests.h"
#include "ui/main_window.h"
#include "ui/param_form.h"
#include "ui/pipeline_runner.h"
#include "ui/project_session.h"
#include "ui/prompt_panel.h"
#include "ui/show_timeline.h"
#include "ui/show_view.h"
#include "ui/source_video_view.h"
#include "ui/stage_list_model.h"
#include "ui/stage_page.h"
#include "ui/startup.h"
#include "ui/timeline_widget.h"

namespace swan::ui::testing {
namespace {

// The fixed window size of the screenshots (tests/data/ui/).
constexpr int kScreenshotWidth = 1280;
constexpr int kScreenshotHeight = 800;
// A preview of the small project takes ~20-40 s on two cores; the safety filter less.
constexpr int kRunTimeoutMs = 240000;
constexpr int kCliTimeoutMs = 120000;
constexpr double kMaxCancelLatencyS = 1.0;
// At least this many drones light the formation of the 40-drone whale at mid-show (measured: the
// plan uses most of the fleet); a view showing no show, or the sky only, has none.
constexpr int kMinLitPixels = 40;
constexpr int kLitLevel = 120;
constexpr int kDrones = 40;
constexpr const char* kTypedPrompt = "A humpback whale breaching out of calm water and falling back.";
constexpr const char* kUnknownSubjectPrompt = "A T-Rex roaring in a jungle.";

cv::Mat ToBgr(const QImage& image) {
  const QImage rgb = image.convertToFormat(QImage::Format_RGB888);
  cv::Mat wrapped(rgb.height(), rgb.width(), CV_8UC3, const_cast<uchar*>(rgb.constBits()),
                  static_cast<std::size_t>(rgb.bytesPerLine()));
  cv::Mat bgr;
  cv::cvtColor(wrapped, bgr, cv::COLOR_RGB2BGR);
  return bgr;
}

int LitPixels(const cv::Mat& bgr) {
  cv::Mat grey;
  cv::cvtColor(bgr, grey, cv::COLOR_BGR2GRAY);
  return cv::countNonZero(grey > kLitLevel);
}

QString Summary(const MainWindow& window, const char* stage) {
  const StageListModel* model = window.Model();
  return model->data(model->index(model->RowOf(QLatin1String(stage))),
                     StageListModel::kSummaryRole)
      .toString();
}

// Runs the real `swan` binary; returns its exit status (stderr goes to the test log on failure).
int RunSwan(const QStringList& arguments, QString* err = nullptr) {
  QProcess process;
  process.start(QStringLiteral(SWAN_CLI_PATH), arguments);
  if (!process.waitForFinished(kCliTimeoutMs)) return -1;
  const QString stderr_text = QString::fromLocal8Bit(process.readAllStandardError());
  if (err) *err = stderr_text;
  if (process.exitCode() != 0) qWarning("swan %s: %s", qPrintable(arguments.join(' ')),
                                        qPrintable(stderr_text));
  return process.exitStatus() == QProcess::NormalExit ? process.exitCode() : -1;
}

// Every file under `dir` by relative path, with its bytes.
std::map<QString, QByteArray> FilesUnder(const QString& dir) {
  std::map<QString, QByteArray> out;
  QDirIterator it(dir, QDir::Files, QDirIterator::Subdirectories);
  while (it.hasNext()) {
    const QString path = it.next();
    QFile file(path);
    if (file.open(QIODevice::ReadOnly)) out[QDir(dir).relativeFilePath(path)] = file.readAll();
  }
  return out;
}

std::map<std::string, std::string> CacheManifests(const QString& project_dir) {
  std::map<std::string, std::string> out;
  std::error_code ec;
  for (const auto& entry :
       std::filesystem::directory_iterator(ToPath(project_dir) / "cache", ec)) {
    std::ifstream manifest(entry.path() / "manifest.json");
    out[entry.path().filename().string()] =
        std::string((std::istreambuf_iterator<char>(manifest)), std::istreambuf_iterator<char>());
  }
  return out;
}

void SaveScreenshot(MainWindow& window, const QString& name) {
  QCoreApplication::processEvents();
  const QImage shot = window.grab().toImage();
  QDir().mkpath(QStringLiteral(SWAN_UI_SCREENSHOT_OUT));
  shot.save(QDir(QStringLiteral(SWAN_UI_SCREENSHOT_OUT)).filePath(name + QStringLiteral(".png")));
  const char* update = std::getenv(swan::testing::kUpdateSnapshotsEnvVar);
  if (update != nullptr && std::string(update) == "1") {
    QDir().mkpath(QStringLiteral(SWAN_UI_SCREENSHOT_DIR));
    shot.save(QDir(QStringLiteral(SWAN_UI_SCREENSHOT_DIR)).filePath(name + QStringLiteral(".png")));
  }
}

// Waits for the window's run to end; returns whether it succeeded.
bool WaitForRun(MainWindow& window, QSignalSpy& ended) {
  if (!ended.wait(kRunTimeoutMs)) {
    qWarning("the run did not end in time: %s", qPrintable(window.RunStatusLabel()->text()));
    return false;
  }
  return ended.takeFirst().at(0).toBool();
}

// Compares the 3D view's pixels with `swan render` of `show_dir` at the view's time and camera.
void CompareViewWithCli(MainWindow& window, const QString& show_dir, const char* camera,
                        const QTemporaryDir& scratch) {
  ShowView* view = window.View();
  const QImage grab = view->grabFramebuffer();
  const cv::Mat actual = ToBgr(grab);
  const QString png = scratch.filePath(QStringLiteral("cli_%1.png").arg(QLatin1String(camera)));
  const QString size = QStringLiteral("%1x%2").arg(grab.width()).arg(grab.height());
  QCOMPARE(RunSwan({QStringLiteral("render"), show_dir, QStringLiteral("--time"),
                    QString::number(window.Timeline()->TimeS(), 'g', 17),
                    QStringLiteral("--camera"), QLatin1String(camera), QStringLiteral("--size"),
                    size, QStringLiteral("-o"), png}),
           0);
  const cv::Mat expected = cv::imread(ToStdString(png), cv::IMREAD_COLOR);
  QVERIFY(!expected.empty());
  const swan::testing::ImageDifference diff = swan::testing::CompareImages(actual, expected);
  if (!diff.comparable ||
      diff.differing_fraction > swan::testing::kSnapshotMaxDifferingFraction) {
    const std::string out = std::string(SWAN_UI_SCREENSHOT_OUT) + "/view_vs_cli_" + camera;
    cv::imwrite(out + ".actual.png", actual);
    cv::imwrite(out + ".expected.png", expected);
    if (!diff.visual.empty()) cv::imwrite(out + ".diff.png", diff.visual);
  }
  QVERIFY(diff.comparable);
  QVERIFY2(diff.differing_fraction <= swan::testing::kSnapshotMaxDifferingFraction,
           qPrintable(QStringLiteral("%1 of the pixels differ (max channel difference %2)")
                          .arg(diff.differing_fraction)
                          .arg(diff.max_channel_difference)));
  QVERIFY2(LitPixels(actual) >= kMinLitPixels, "the view shows no lit drones");
}

void SetUpSmallProject(ProjectSession& session, const QString& dir) {
  QVERIFY(session.Create(dir).has_value());
  for (const auto& [name, value] : std::vector<std::pair<QString, nlohmann::json>>{
           {QStringLiteral("video.frames"), 12},
           {QStringLiteral("video.width_px"), 320},
           {QStringLiteral("video.height_px"), 180},
           {QStringLiteral("project.drones"), kDrones}}) {
    const auto ok = session.Set(name, value);
    QVERIFY2(ok.has_value(), ok ? "" : ok.error().message.c_str());
  }
  QVERIFY(session.Save().has_value());
}

}  // namespace

class WorkflowTest : public QObject {
  Q_OBJECT

 private Q_SLOTS:
  void FromAPromptToAnExportedCertifiedShowInTheWindow() {
    QTemporaryDir dir;
    QTemporaryDir scratch;
    ProjectSession session(app::BuildRegistry());
    SetUpSmallProject(session, dir.path());
    if (QTest::currentTestFailed()) return;
    MainWindow window(&session);
    window.resize(kScreenshotWidth, kScreenshotHeight);
    window.show();
    QVERIFY(QTest::qWaitForWindowExposed(&window));
    window.activateWindow();
    QVERIFY(QTest::qWaitForWindowActive(&window));
    QSignalSpy ended(&window, &MainWindow::runEnded);
    PromptPanel* panel = window.Panel();
    QVERIFY(panel->PreviewButton()->isVisible());
    QVERIFY(!window.View()->HasShow());
    SaveScreenshot(window, QStringLiteral("1_new_project"));

    // Type a prompt as a user would.
    QPlainTextEdit* prompt = panel->PromptEdit();
    prompt->setFocus();
    prompt->selectAll();
    QTest::keyClicks(prompt, QLatin1String(kTypedPrompt));
    QCOMPARE(session.CurrentProject()->Settings().prompt, std::string(kTypedPrompt));
    QVERIFY(window.isWindowModified());

    // Preview with the keyboard from the prompt.
    QTest::keyClick(prompt, Qt::Key_Return, Qt::ControlModifier);
    QVERIFY(window.Runner()->IsRunning());
    QVERIFY(!panel->PreviewButton()->isEnabled());
    QVERIFY(panel->CancelButton()->isEnabled());
    QVERIFY(WaitForRun(window, ended));
    for (const char* stage : {"prompt", "video", "segment", "track", "plan"}) {
      QCOMPARE(window.Model()->StateOf(QLatin1String(stage)), StageState::kCached);
    }
    QCOMPARE(window.Model()->StateOf(QStringLiteral("safety")), StageState::kNotRun);
    QVERIFY(window.View()->HasShow());
    QCOMPARE(window.View()->DisplayedKind(), DisplayedShow::kPlan);
    QVERIFY(window.Artifacts().plan != nullptr);
    QVERIFY(window.Artifacts().safe == nullptr);
    QVERIFY2(window.CertificateLabel()->text().contains(QStringLiteral("Not certified")),
             qPrintable(window.CertificateLabel()->text()));
    const ShowPhases& phases = window.Timeline()->Phases();
    QVERIFY(phases.HasFormation());
    QCOMPARE(window.Timeline()->DurationS(), window.Artifacts().plan->duration_s);
    // The view opens at the middle of the formation.
    QCOMPARE(window.Timeline()->TimeS(), 0.5 * (phases.formation_begin_s + phases.formation_end_s));
    SaveScreenshot(window, QStringLiteral("2_preview"));

    // The 3D view shows the same pixels as `swan render` of the plan.
    const QString plan_dir = PathToQString(window.Artifacts().DirOf("plan"));
    CompareViewWithCli(window, plan_dir, "audience", scratch);
    if (QTest::currentTestFailed()) return;
    window.View()->SetCameraPreset(render::CameraPreset::kTop);
    CompareViewWithCli(window, plan_dir, "top", scratch);
    if (QTest::currentTestFailed()) return;
    window.View()->SetCameraPreset(render::CameraPreset::kAudience);

    // Scrub: a click on the timeline bar moves the show time; the source video follows the
    // formation's time map.
    TimelineBar* bar = window.TimelineControls()->Bar();
    const int x = bar->XAtTime(0.5 * (phases.formation_begin_s + phases.formation_end_s));
    QTest::mouseClick(bar, Qt::LeftButton, Qt::NoModifier, QPoint(x, bar->height() / 2));
    const double scrubbed = window.Timeline()->TimeS();
    QCOMPARE(scrubbed, bar->TimeAtX(x));
    QCOMPARE(window.View()->TimeS(), scrubbed);
    const SourceClip& clip = *window.Artifacts().clip;
    const int expected_frame = std::clamp(
        static_cast<int>(std::floor(SourceVideoTimeAt(phases, scrubbed, clip.DurationS()) *
                                        clip.fps +
                                    1e-9)),
        0, clip.frame_count - 1);
    QCOMPARE(window.SourceView()->FrameIndex(), expected_frame);
    QVERIFY(!window.SourceView()->FrameWidget()->Frame().isNull());
    // Keyboard: a frame step and play/pause.
    QTest::keyClick(&window, Qt::Key_Right);
    QVERIFY(std::abs(window.Timeline()->TimeS() - (scrubbed + ShowTimeline::kFrameStepS)) < 1e-9);
    QTest::keyClick(&window, Qt::Key_Space);
    QVERIFY(window.Timeline()->IsPlaying());
    QTest::qWait(200);
    QTest::keyClick(&window, Qt::Key_Space);
    QVERIFY(!window.Timeline()->IsPlaying());
    QVERIFY(window.Timeline()->TimeS() > scrubbed + ShowTimeline::kFrameStepS);
    // Clicking a warning that has a time moves the timeline to it.
    QListWidget* warnings = window.WarningsList();
    bool clicked_timed_warning = false;
    for (int i = 0; i < warnings->count(); ++i) {
      QListWidgetItem* item = warnings->item(i);
      if (!(item->flags() & Qt::ItemIsEnabled) || !item->text().contains(QStringLiteral(" s "))) {
        continue;
      }
      const QRect rect = warnings->visualItemRect(item);
      window.Timeline()->SetTime(0.0);
      QTest::mouseClick(warnings->viewport(), Qt::LeftButton, Qt::NoModifier, rect.center());
      bool at_marker = false;
      for (const auto& marker : window.Timeline()->Markers()) {
        at_marker = at_marker || (marker.kind == MarkerKind::kWarning &&
                                  marker.time_s == window.Timeline()->TimeS());
      }
      QVERIFY2(at_marker && window.Timeline()->TimeS() > 0.0, qPrintable(item->text()));
      clicked_timed_warning = true;
      break;
    }
    bool has_warning_marker = false;
    for (const auto& marker : window.Timeline()->Markers()) {
      has_warning_marker = has_warning_marker || marker.kind == MarkerKind::kWarning;
    }
    QCOMPARE(clicked_timed_warning, has_warning_marker);
    window.Timeline()->SetTime(scrubbed);
    window.SourceView()->PointsToggle()->setChecked(true);
    window.SourceView()->MaskToggle()->setChecked(true);
    SaveScreenshot(window, QStringLiteral("3_scrubbed_with_mask_and_points"));

    // Change a tracker parameter in its form: track and every later stage turn stale at once.
    window.SelectEntry(QStringLiteral("track"));
    QCOMPARE(window.CurrentPage()->Group(), QStringLiteral("track"));
    auto* repel = qobject_cast<QDoubleSpinBox*>(
        window.CurrentPage()->Form()->EditorFor(QStringLiteral("repel_weight")));
    QVERIFY(repel);
    repel->setValue(0.9);
    QCOMPARE(session.CurrentProject()->Stage("track").params.at("repel_weight").get<double>(), 0.9);
    for (const char* stage : {"prompt", "video", "segment"}) {
      QCOMPARE(window.Model()->StateOf(QLatin1String(stage)), StageState::kCached);
    }
    for (const char* stage : {"track", "plan"}) {
      QCOMPARE(window.Model()->StateOf(QLatin1String(stage)), StageState::kStale);
    }
    QVERIFY(Summary(window, "track").contains(QStringLiteral("stale")));
    SaveScreenshot(window, QStringLiteral("4_tracker_parameter_stale"));

    // Cancel (Esc) in the middle of tracking: the earlier artifacts stay exactly as they were.
    const auto before_cancel = CacheManifests(dir.path());
    const auto plan_before = window.Artifacts().plan;
    QElapsedTimer since_cancel;
    QMetaObject::Connection on_start = connect(
        window.Runner(), &PipelineRunner::stageStarted, this, [&](const QString& stage) {
          if (stage != QStringLiteral("track") || since_cancel.isValid()) return;
          since_cancel.start();
          QTest::keyClick(&window, Qt::Key_Escape);
        });
    QSignalSpy cancelled(window.Runner(), &PipelineRunner::runCancelled);
    QVERIFY(window.Preview());
    QVERIFY(!WaitForRun(window, ended));
    disconnect(on_start);
    QCOMPARE(cancelled.count(), 1);
    QVERIFY2(since_cancel.elapsed() < kMaxCancelLatencyS * 1000.0,
             qPrintable(QString::number(since_cancel.elapsed())));
    QCOMPARE(window.Model()->StateOf(QStringLiteral("track")), StageState::kCancelled);
    QCOMPARE(window.Model()->StateOf(QStringLiteral("segment")), StageState::kCached);
    QCOMPARE(window.Model()->StateOf(QStringLiteral("plan")), StageState::kStale);
    window.Runner()->WaitForWorker();
    QVERIFY(CacheManifests(dir.path()) == before_cancel);
    QCOMPARE(window.Artifacts().plan, plan_before);
    QVERIFY(window.RunStatusLabel()->text().contains(QStringLiteral("Cancelled")));

    // Preview again: exactly the track stage and the ones after it recompute.
    QVERIFY(window.Preview());
    QVERIFY(WaitForRun(window, ended));
    std::map<std::string, pipeline::StageStatus> statuses;
    for (const auto& report : window.Runner()->LastReports()) statuses[report.stage] = report.status;
    QCOMPARE(statuses.size(), std::size_t{5});
    for (const char* stage : {"prompt", "video", "segment"}) {
      QVERIFY2(statuses.at(stage) == pipeline::StageStatus::kCacheHit, stage);
    }
    for (const char* stage : {"track", "plan"}) {
      QVERIFY2(statuses.at(stage) == pipeline::StageStatus::kComputed, stage);
    }
    QVERIFY(window.Artifacts().plan != plan_before);

    // Run the safety filter: the flyable show replaces the plan and its certificate passes.
    panel->SafetyButton()->click();
    QVERIFY(WaitForRun(window, ended));
    for (const char* stage : {"safety", "simulate", "report"}) {
      QCOMPARE(window.Model()->StateOf(QLatin1String(stage)), StageState::kCached);
    }
    QVERIFY(window.Artifacts().certificate.has_value());
    QVERIFY(window.Artifacts().certificate->passed);
    QVERIFY2(window.CertificateLabel()->text().contains(QStringLiteral("Certificate: PASSED")),
             qPrintable(window.CertificateLabel()->text()));
    QCOMPARE(window.View()->DisplayedKind(), DisplayedShow::kSafe);
    // The closest approach is marked on the timeline.
    bool has_closest = false;
    for (const auto& marker : window.Timeline()->Markers()) {
      has_closest = has_closest || marker.kind == MarkerKind::kClosestApproach;
    }
    QVERIFY(has_closest);
    const QString safety_dir = PathToQString(window.Artifacts().DirOf("safety"));
    CompareViewWithCli(window, safety_dir, "audience", scratch);
    if (QTest::currentTestFailed()) return;
    SaveScreenshot(window, QStringLiteral("5_safety_filter_certified"));

    // Export: the same files as `swan export` writes for the same flyable show.
    const QString exported = scratch.filePath(QStringLiteral("studio_export"));
    QVERIFY(window.ExportTo(exported));
    QVERIFY(WaitForRun(window, ended));
    QCOMPARE(window.LastExportDir(), exported);
    const QString cli_export = scratch.filePath(QStringLiteral("cli_export"));
    QCOMPARE(RunSwan({QStringLiteral("export"), safety_dir, QStringLiteral("-o"), cli_export}), 0);
    const auto studio_files = FilesUnder(exported);
    const auto cli_files = FilesUnder(cli_export);
    QVERIFY(studio_files.size() > 4);
    QVERIFY(studio_files.count(QStringLiteral("export.json")) == 1);
    QVERIFY(studio_files.count(QStringLiteral("skyc/show.skyc")) == 1);
    QCOMPARE(studio_files.size(), cli_files.size());
    for (const auto& [path, bytes] : cli_files) {
      QVERIFY2(studio_files.count(path) == 1, qPrintable(path));
      QVERIFY2(studio_files.at(path) == bytes, qPrintable(path));
    }
    SaveScreenshot(window, QStringLiteral("6_exported"));

    // Nothing was written over project.json unasked; the edits wait in the recovery file.
    QVERIFY(session.IsModified());
    QVERIFY(QFile::exists(QDir(dir.path()).filePath(ToQString(kRecoveryFileName))));
    std::ifstream saved(ToPath(QDir(dir.path()).filePath(QStringLiteral("project.json"))));
    const auto on_disk = nlohmann::json::parse(saved, nullptr, false);
    QCOMPARE(on_disk.at("project").at("prompt").get<std::string>(),
             std::string(pipeline::kDefaultPrompt));

    // Saved and opened again, the project comes back from the cache as it was left.
    QVERIFY(session.Save().has_value());
    ProjectSession reopened_session(app::BuildRegistry());
    MainWindow reopened(&reopened_session);
    reopened.show();
    QVERIFY(QTest::qWaitForWindowExposed(&reopened));
    QVERIFY(reopened.OpenProject(dir.path()));
    for (const char* stage : {"prompt", "video", "segment", "track", "plan", "safety", "simulate",
                              "report", "export"}) {
      QCOMPARE(reopened.Model()->StateOf(QLatin1String(stage)), StageState::kCached);
    }
    QCOMPARE(reopened.View()->DisplayedKind(), DisplayedShow::kSafe);
    QVERIFY(reopened.CertificateLabel()->text().contains(QStringLiteral("Certificate: PASSED")));
  }

  void AStageThatFailsShowsItsMessageAndTheWindowStaysUsable() {
    QTemporaryDir dir;
    ProjectSession session(app::BuildRegistry());
    SetUpSmallProject(session, dir.path());
    if (QTest::currentTestFailed()) return;
    MainWindow window(&session);
    window.resize(kScreenshotWidth, kScreenshotHeight);
    window.show();
    QVERIFY(QTest::qWaitForWindowExposed(&window));
    QSignalSpy ended(&window, &MainWindow::runEnded);
    PromptPanel* panel = window.Panel();
    panel->PromptEdit()->setPlainText(QLatin1String(kUnknownSubjectPrompt));
    QCOMPARE(session.CurrentProject()->Settings().prompt, std::string(kUnknownSubjectPrompt));
    panel->PreviewButton()->click();
    QVERIFY(!WaitForRun(window, ended));
    QCOMPARE(window.Model()->StateOf(QStringLiteral("prompt")), StageState::kCached);
    QCOMPARE(window.Model()->StateOf(QStringLiteral("video")), StageState::kFailed);
    const QString summary = Summary(window, "video");
    QVERIFY2(summary.startsWith(QStringLiteral("failed:")), qPrintable(summary));
    // The studio's own message, which says what to do instead.
    QVERIFY2(summary.contains(QStringLiteral("--video.backend=comfyui")), qPrintable(summary));
    QVERIFY2(window.RunStatusLabel()->text().contains(QStringLiteral("Stage 'video' failed")),
             qPrintable(window.RunStatusLabel()->text()));
    SaveScreenshot(window, QStringLiteral("7_failed_stage"));

    // Usable: the buttons are back, a studio clip can be chosen and the prompt edited.
    QVERIFY(panel->PreviewButton()->isEnabled());
    QVERIFY(!panel->CancelButton()->isEnabled());
    const int whale = panel->ClipBox()->findData(QStringLiteral("whale-breach"));
    QVERIFY(whale >= 0);
    panel->ClipBox()->setCurrentIndex(whale);
    QCOMPARE(session.CurrentProject()->Stage("video").params.at("subject").get<std::string>(),
             std::string("whale"));
    QCOMPARE(session.CurrentProject()->Stage("video").params.at("studio_from_prompt").get<bool>(),
             false);
    QCOMPARE(panel->ClipBox()->currentIndex(), whale);
    // The stage list says the failed stage's inputs changed.
    QVERIFY(window.Model()->StateOf(QStringLiteral("prompt")) == StageState::kStale);
  }

  void ANewUserGetsTheDefaultProjectWithAVisiblePreviewButton() {
    QTemporaryDir work;
    const QString previous = QDir::currentPath();
    QVERIFY(QDir::setCurrent(work.path()));
    QSettings settings(work.filePath(QStringLiteral("settings.ini")), QSettings::IniFormat);
    const QString dir = StartupProjectDir({}, settings);
    QCOMPARE(dir, QStringLiteral("out/default"));
    {
      ProjectSession session(app::BuildRegistry());
      MainWindow window(&session);
      window.show();
      QVERIFY(QTest::qWaitForWindowExposed(&window));
      QVERIFY(window.OpenOrCreateProject(dir));
      QVERIFY(QFile::exists(work.filePath(QStringLiteral("out/default/project.json"))));
      QCOMPARE(session.CurrentProject()->Settings().prompt, std::string(pipeline::kDefaultPrompt));
      QCOMPARE(window.Panel()->PromptEdit()->toPlainText(),
               QLatin1String(pipeline::kDefaultPrompt));
      QVERIFY(window.Panel()->PreviewButton()->isVisible());
      QVERIFY(window.Panel()->PreviewButton()->isEnabled());
      QVERIFY(window.PreviewAction()->shortcuts().contains(
          QKeySequence(Qt::CTRL | Qt::Key_Return)));
      // Window layout and the last project come back next time.
      window.findChild<QSplitter*>(QStringLiteral("view_splitter"))->setSizes({700, 300});
      const QList<int> sizes = window.findChild<QSplitter*>(QStringLiteral("view_splitter"))->sizes();
      window.SaveSettings(settings);
      ProjectSession other_session(app::BuildRegistry());
      MainWindow other(&other_session);
      other.RestoreSettings(settings);
      other.show();
      QVERIFY(QTest::qWaitForWindowExposed(&other));
      QCOMPARE(other.findChild<QSplitter*>(QStringLiteral("view_splitter"))->sizes(), sizes);
    }
    QCOMPARE(StartupProjectDir({}, settings),
             QDir(work.filePath(QStringLiteral("out/default"))).absolutePath());
    QCOMPARE(StartupProjectDir({QStringLiteral("elsewhere")}, settings),
             QStringLiteral("elsewhere"));
    QVERIFY(QDir::setCurrent(previous));
  }

  void ReopeningAProjectWithUnsavedEditsOffersTheRecoveryFile() {
    QTemporaryDir dir;
    {
      ProjectSession session(app::BuildRegistry());
      QVERIFY(CreateSampleProject(session.Registry(), dir.path()));
      QVERIFY(session.Open(dir.path()).has_value());
      QVERIFY(session.Set(QStringLiteral("project.drones"), 77).has_value());
      QVERIFY(session.HasRecovery());
      // The session ends without saving (a crash, or the machine going down).
    }
    std::ifstream file(ToPath(QDir(dir.path()).filePath(QStringLiteral("project.json"))));
    QCOMPARE(nlohmann::json::parse(file).at("project").at("drones").get<int>(),
             SampleSettings().drones);
    ProjectSession session(app::BuildRegistry());
    MainWindow window(&session);
    window.show();
    QVERIFY(QTest::qWaitForWindowExposed(&window));
    bool asked = false;
    QTimer::singleShot(0, [&asked] {
      auto* box = qobject_cast<QMessageBox*>(QApplication::activeModalWidget());
      if (!box) return;
      asked = true;
      box->button(QMessageBox::Yes)->click();
    });
    QVERIFY(window.OpenProject(dir.path()));
    QVERIFY(asked);
    QCOMPARE(session.CurrentProject()->Settings().drones, 77);
    QVERIFY(session.IsModified());
    QVERIFY(session.Save().has_value());
    QVERIFY(!session.HasRecovery());
  }
};

int RunWorkflowTests(int argc, char** argv) {
  WorkflowTest test;
  return QTest::qExec(&test, argc, argv);
}

}  // namespace swan::ui::testing

#include "workflow_test.moc"
