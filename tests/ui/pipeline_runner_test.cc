// The worker-thread runner and the stage list's live state, over a registry of small real stages
// whose speed the test controls: a "source" stage that writes a file, a "slow" stage that reports
// progress until cancelled or done, and a "fragile" stage that fails when its parameter says so.
#include "ui/pipeline_runner.h"

#include <QCoreApplication>
#include <QElapsedTimer>
#include <QSignalSpy>
#include <QTemporaryDir>
#include <QThread>
#include <QtTest>
#include <atomic>
#include <chrono>
#include <filesystem>
#include <fstream>
#include <map>
#include <thread>

#include "core/common/params.h"
#include "core/pipeline/pipeline.h"
#include "tests/ui/ui_tests.h"
#include "ui/project_session.h"
#include "ui/stage_list_model.h"

namespace swan::ui::testing {
namespace {

// The bound on Cancel: the run stops within a second.
constexpr double kMaxCancelLatencyS = 1.0;
// How long the test waits for a run's final signal.
constexpr int kRunTimeoutMs = 20000;
// The slow stage's step: it polls the cancel flag between steps.
constexpr auto kSlowStep = std::chrono::milliseconds(5);

struct SlowParams {
  int steps = 40;
  bool fail = false;
};

const ParamTable<SlowParams>& SlowTable(const char* group) {
  static const auto slow = ParamTable<SlowParams>("slow")
                               .Int("steps", &SlowParams::steps, "steps", 1, 1000000,
                                    "How many 5 ms steps the stage takes")
                               .Bool("fail", &SlowParams::fail, "Fail after the first step");
  static const auto fragile = ParamTable<SlowParams>("fragile")
                                  .Int("steps", &SlowParams::steps, "steps", 1, 1000000,
                                       "How many 5 ms steps the stage takes")
                                  .Bool("fail", &SlowParams::fail, "Fail after the first step");
  return std::string_view(group) == "slow" ? slow : fragile;
}

Expected<pipeline::StageOutcome> RunSlow(const pipeline::StageContext& ctx) {
  const int steps = ctx.params.at("steps").get<int>();
  const bool fail = ctx.params.at("fail").get<bool>();
  for (int i = 0; i < steps; ++i) {
    if (ctx.progress.IsCancelled()) return MakeError(ErrorCode::kCancelled, "cancelled");
    std::this_thread::sleep_for(kSlowStep);
    ctx.progress.Report(static_cast<double>(i + 1) / steps, "step " + std::to_string(i + 1));
    if (fail) {
      return MakeError(ErrorCode::kInvalidParams,
                       "fragile.fail is true, so this stage fails (set it to false)");
    }
  }
  std::ofstream(ctx.output_dir / "done.txt") << steps;
  return pipeline::StageOutcome{};
}

pipeline::StageRegistry SlowRegistry() {
  pipeline::StageRegistry registry;
  pipeline::StageDefinition source;
  source.name = "source";
  source.title = "Source";
  source.doc = "Writes one file";
  source.backends = {pipeline::StageBackend{
      "standard", "", 1,
      [](const pipeline::StageContext& ctx) -> Expected<pipeline::StageOutcome> {
        std::ofstream(ctx.output_dir / "source.txt") << ctx.project.prompt;
        return pipeline::StageOutcome{};
      },
      {}}};
  [[maybe_unused]] auto added = registry.Add(std::move(source));
  for (const char* name : {"slow", "fragile"}) {
    pipeline::StageDefinition stage;
    stage.name = name;
    stage.title = name;
    stage.doc = "Takes its time";
    stage.inputs = {std::string(name) == "slow" ? "source" : "slow"};
    stage.params = SlowTable(name).Schema();
    stage.backends = {pipeline::StageBackend{"standard", "", 1, RunSlow, {}}};
    added = registry.Add(std::move(stage));
  }
  return registry;
}

// The cache's artifact folders and their manifests' content, by folder name.
std::map<std::string, std::string> CacheContents(const QString& project_dir) {
  std::map<std::string, std::string> out;
  const std::filesystem::path cache = ToPath(project_dir) / "cache";
  std::error_code ec;
  for (const auto& entry : std::filesystem::directory_iterator(cache, ec)) {
    std::ifstream manifest(entry.path() / "manifest.json");
    std::string text((std::istreambuf_iterator<char>(manifest)), std::istreambuf_iterator<char>());
    out[entry.path().filename().string()] = text;
  }
  return out;
}

}  // namespace

class PipelineRunnerTest : public QObject {
  Q_OBJECT

 private Q_SLOTS:
  void ARunReportsEveryStageInOrderOnTheGuiThreadAndTheListShowsThemCached() {
    QTemporaryDir dir;
    ProjectSession session(SlowRegistry());
    QVERIFY(CreateSampleProject(session.Registry(), dir.path()));
    QVERIFY(session.Open(dir.path()).has_value());
    PipelineRunner runner;
    StageListModel model(&session);
    model.AttachRunner(&runner);
    QCOMPARE(model.StateOf(QStringLiteral("slow")), StageState::kNotRun);

    QStringList order;
    bool all_on_gui_thread = true;
    bool saw_running_with_progress = false;
    const auto note = [&](const QString& event) {
      order << event;
      all_on_gui_thread = all_on_gui_thread && QThread::currentThread() == qApp->thread();
    };
    connect(&runner, &PipelineRunner::stageStarted, this,
            [&](const QString& stage) { note(QStringLiteral("start ") + stage); });
    connect(&runner, &PipelineRunner::stageFinished, this,
            [&](const QString& stage, const QString& status) {
              note(QStringLiteral("finish ") + stage + QStringLiteral(" ") + status);
            });
    connect(&runner, &PipelineRunner::stageProgress, this, [&](const QString& stage) {
      all_on_gui_thread = all_on_gui_thread && QThread::currentThread() == qApp->thread();
      const int row = model.RowOf(stage);
      saw_running_with_progress =
          saw_running_with_progress ||
          (model.StateOf(stage) == StageState::kRunning &&
           model.data(model.index(row), StageListModel::kFractionRole).toDouble() > 0.0 &&
           model.data(model.index(row), StageListModel::kSummaryRole)
               .toString()
               .startsWith(QStringLiteral("running")));
    });
    QSignalSpy succeeded(&runner, &PipelineRunner::runSucceeded);
    QVERIFY(runner.Start(session.Registry(), *session.CurrentProject(), {}));
    QVERIFY(runner.IsRunning());
    // Everything is queued until the pipeline reaches it.
    QCOMPARE(model.StateOf(QStringLiteral("fragile")), StageState::kQueued);
    // A second run is refused while one is in progress.
    QVERIFY(!runner.Start(session.Registry(), *session.CurrentProject(), {}));
    QVERIFY(succeeded.wait(kRunTimeoutMs));
    QVERIFY(!runner.IsRunning());
    QVERIFY(all_on_gui_thread);
    QVERIFY(saw_running_with_progress);
    const QStringList expected = {
        QStringLiteral("start source"),  QStringLiteral("finish source computed"),
        QStringLiteral("start slow"),    QStringLiteral("finish slow computed"),
        QStringLiteral("start fragile"), QStringLiteral("finish fragile computed")};
    QCOMPARE(order, expected);
    for (const char* stage : {"source", "slow", "fragile"}) {
      QCOMPARE(model.StateOf(QLatin1String(stage)), StageState::kCached);
    }
    QVERIFY(runner.LastSummary().has_value());
    QCOMPARE(runner.LastReports().size(), std::size_t{3});

    // A second run takes everything from the cache.
    order.clear();
    QVERIFY(runner.Start(session.Registry(), *session.CurrentProject(), {}));
    QVERIFY(succeeded.wait(kRunTimeoutMs));
    QCOMPARE(order, QStringList({QStringLiteral("finish source cached"),
                                 QStringLiteral("finish slow cached"),
                                 QStringLiteral("finish fragile cached")}));
  }

  void EditingAParameterMarksThatStageAndTheStagesAfterItStaleAtOnce() {
    QTemporaryDir dir;
    ProjectSession session(SlowRegistry());
    QVERIFY(CreateSampleProject(session.Registry(), dir.path()));
    QVERIFY(session.Open(dir.path()).has_value());
    PipelineRunner runner;
    StageListModel model(&session);
    model.AttachRunner(&runner);
    QSignalSpy succeeded(&runner, &PipelineRunner::runSucceeded);
    QVERIFY(runner.Start(session.Registry(), *session.CurrentProject(), {}));
    QVERIFY(succeeded.wait(kRunTimeoutMs));

    QVERIFY(session.Set(QStringLiteral("slow.steps"), 41).has_value());
    // At once, without waiting for the debounced cache check.
    QCOMPARE(model.StateOf(QStringLiteral("source")), StageState::kCached);
    QCOMPARE(model.StateOf(QStringLiteral("slow")), StageState::kStale);
    QCOMPARE(model.StateOf(QStringLiteral("fragile")), StageState::kStale);
    QCOMPARE(model.data(model.index(model.RowOf(QStringLiteral("slow"))),
                        StageListModel::kCacheStatusRole)
                 .toString(),
             QStringLiteral("stale"));
    // The cache check agrees once it has run.
    model.RefreshCacheStatus();
    QCOMPARE(model.StateOf(QStringLiteral("source")), StageState::kCached);
    QCOMPARE(model.StateOf(QStringLiteral("slow")), StageState::kStale);

    // Editing the project group makes every stage stale.
    QVERIFY(session.Set(QStringLiteral("project.seed"), 99).has_value());
    QCOMPARE(model.StateOf(QStringLiteral("source")), StageState::kStale);
  }

  void CancelStopsTheRunningStageWithinASecondAndLeavesEarlierArtifactsUnchanged() {
    QTemporaryDir dir;
    ProjectSession session(SlowRegistry());
    QVERIFY(CreateSampleProject(session.Registry(), dir.path()));
    QVERIFY(session.Open(dir.path()).has_value());
    PipelineRunner runner;
    StageListModel model(&session);
    model.AttachRunner(&runner);
    QSignalSpy succeeded(&runner, &PipelineRunner::runSucceeded);
    QVERIFY(runner.Start(session.Registry(), *session.CurrentProject(), {}));
    QVERIFY(succeeded.wait(kRunTimeoutMs));
    const auto before = CacheContents(dir.path());
    QCOMPARE(before.size(), std::size_t{3});

    // A slow stage of about 100 s: only Cancel ends it in time.
    QVERIFY(session.Set(QStringLiteral("slow.steps"), 20000).has_value());
    QSignalSpy cancelled(&runner, &PipelineRunner::runCancelled);
    bool cancel_sent = false;
    QElapsedTimer since_cancel;
    connect(&runner, &PipelineRunner::stageProgress, this,
            [&](const QString& stage, double fraction) {
              if (cancel_sent || stage != QStringLiteral("slow") || fraction <= 0.0) return;
              cancel_sent = true;
              since_cancel.start();
              runner.Cancel();
            });
    QVERIFY(runner.Start(session.Registry(), *session.CurrentProject(), {}));
    QVERIFY(cancelled.wait(kRunTimeoutMs));
    const double latency_s = static_cast<double>(since_cancel.elapsed()) / 1000.0;
    QVERIFY2(latency_s < kMaxCancelLatencyS, qPrintable(QString::number(latency_s)));
    QVERIFY(runner.LastCancelLatencyS() >= 0.0);
    QVERIFY(runner.LastCancelLatencyS() < kMaxCancelLatencyS);
    QCOMPARE(cancelled.takeFirst().at(0).toString(), QStringLiteral("slow"));
    QCOMPARE(model.StateOf(QStringLiteral("slow")), StageState::kCancelled);
    QCOMPARE(model.StateOf(QStringLiteral("source")), StageState::kCached);
    // The stage after it never ran and keeps its earlier state.
    QCOMPARE(model.StateOf(QStringLiteral("fragile")), StageState::kStale);
    runner.WaitForWorker();
    QCOMPARE(CacheContents(dir.path()), before);
  }

  void AFailingStageShowsItsMessageAndTheNextRunWorks() {
    QTemporaryDir dir;
    ProjectSession session(SlowRegistry());
    QVERIFY(CreateSampleProject(session.Registry(), dir.path()));
    QVERIFY(session.Open(dir.path()).has_value());
    QVERIFY(session.Set(QStringLiteral("fragile.fail"), true).has_value());
    PipelineRunner runner;
    StageListModel model(&session);
    model.AttachRunner(&runner);
    QSignalSpy failed(&runner, &PipelineRunner::runFailed);
    QVERIFY(runner.Start(session.Registry(), *session.CurrentProject(), {}));
    QVERIFY(failed.wait(kRunTimeoutMs));
    const QList<QVariant> args = failed.takeFirst();
    QCOMPARE(args.at(0).toString(), QStringLiteral("fragile"));
    QVERIFY2(args.at(1).toString().contains(QStringLiteral("fragile.fail is true")),
             qPrintable(args.at(1).toString()));
    QCOMPARE(model.StateOf(QStringLiteral("fragile")), StageState::kFailed);
    const QString summary =
        model.data(model.index(model.RowOf(QStringLiteral("fragile"))), StageListModel::kSummaryRole)
            .toString();
    QVERIFY2(summary.startsWith(QStringLiteral("failed:")) &&
                 summary.contains(QStringLiteral("set it to false")),
             qPrintable(summary));
    QCOMPARE(model.StateOf(QStringLiteral("slow")), StageState::kCached);
    QVERIFY(runner.LastSummary() == std::nullopt);
    QCOMPARE(runner.LastReports().size(), std::size_t{2});

    QVERIFY(session.Set(QStringLiteral("fragile.fail"), false).has_value());
    QSignalSpy succeeded(&runner, &PipelineRunner::runSucceeded);
    QVERIFY(runner.Start(session.Registry(), *session.CurrentProject(), {}));
    QVERIFY(succeeded.wait(kRunTimeoutMs));
    QCOMPARE(model.StateOf(QStringLiteral("fragile")), StageState::kCached);
  }

  void ProgressFromManyReportsNeverFloodsTheEventQueue() {
    QTemporaryDir dir;
    ProjectSession session(SlowRegistry());
    QVERIFY(CreateSampleProject(session.Registry(), dir.path()));
    QVERIFY(session.Open(dir.path()).has_value());
    QVERIFY(session.Set(QStringLiteral("slow.steps"), 200).has_value());
    PipelineRunner runner;
    int progress_events = 0;
    connect(&runner, &PipelineRunner::stageProgress, this, [&] { ++progress_events; });
    QSignalSpy succeeded(&runner, &PipelineRunner::runSucceeded);
    QVERIFY(runner.Start(session.Registry(), *session.CurrentProject(), {}));
    QVERIFY(succeeded.wait(kRunTimeoutMs));
    // 200 + 40 reports; the adapter delivers at most one per report, and at least one.
    QVERIFY(progress_events >= 1);
    QVERIFY(progress_events <= 240);
  }
};

int RunPipelineRunnerTests(int argc, char** argv) {
  PipelineRunnerTest test;
  return QTest::qExec(&test, argc, argv);
}

}  // namespace swan::ui::testing

#include "pipeline_runner_test.moc"
