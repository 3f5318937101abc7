// swan_studio_bench: the authoring window's speed figures (issue 28), measured on the real widgets
// under a real X server (run it under xvfb-run; QOpenGLWidget needs one):
//
//   xvfb-run -a -s "-screen 0 1920x1080x24" build/ci/tests/bench/swan_studio_bench [--json]
//       [--drones 2000,10000] [--frames 240] [--safety-drones 2000] [--safety-seconds 30]
//
// 1. Scrub redraw rate: a ShowView of 1280x720 in its own window shows a synthetic show
//    (render/show/synthetic_show.h); each redraw moves to a new show time and draws the whole
//    frame. Two figures per show: "on screen" (repaint, composed into the window and finished
//    with glFinish: what the user sees) and "read back" (grabFramebuffer: drawn and read into
//    memory).
// 2. Loading: a 2000-drone show artifact (SaveShowPlan) loaded with the window's loader
//    (LoadProjectArtifacts) and drawn once.
// 3. Event-loop gaps while a safety filter runs: the real `safety` stage over a 2000-drone
//    formation plan (core/safety/synthetic_plans.h, as `swan bench safety --scenario formation`)
//    runs through the window's PipelineRunner; a 5 ms timer records the longest gap between its
//    ticks, over the first half of --safety-seconds with the view idle and over the second half
//    with the view playing the 2000-drone show (and, for reference, over 5 s before the run with
//    nothing running). Then the run is cancelled (the time it takes to stop is printed too).
//
// Not run by CTest (DESIGN.md §7). Prints one JSON object with --json, else a short table.
#include <QApplication>
#include <QCommandLineParser>
#include <QElapsedTimer>
#include <QEventLoop>
#include <QJsonArray>
#include <QJsonDocument>
#include <QJsonObject>
#include <QOpenGLContext>
#include <QOpenGLFunctions>
#include <QSurfaceFormat>
#include <QTemporaryDir>
#include <QTimer>
#include <algorithm>
#include <cstdio>
#include <cstdlib>
#include <fstream>
#include <memory>

#include "core/model/show_plan.h"
#include "core/pipeline/pipeline.h"
#include "core/pipeline/project.h"
#include "core/safety/safety_stage.h"
#include "core/safety/synthetic_plans.h"
#include "render/show/synthetic_show.h"
#include "ui/pipeline_runner.h"
#include "ui/project_artifacts.h"
#include "ui/qt_adapter.h"
#include "ui/show_timeline.h"
#include "ui/show_view.h"

namespace {

using swan::ui::ShowView;

constexpr int kViewWidth = 1280;
constexpr int kViewHeight = 720;
constexpr double kShowDurationS = 60.0;
constexpr int kGapTimerMs = 5;
constexpr int kWarmupFrames = 10;
constexpr int kBaselineMs = 5000;

struct ScrubResult {
  int drones = 0;
  double on_screen_fps = 0.0;
  double on_screen_ms = 0.0;
  double read_back_fps = 0.0;
  double read_back_ms = 0.0;
  double draw_ms = 0.0;  // paintGL alone (ShowView::frameDrawn), averaged
};

std::shared_ptr<const swan::Show> Synthetic(int drones) {
  swan::render::SyntheticShowParams params;
  params.drone_count = drones;
  params.duration_s = kShowDurationS;
  auto show = swan::render::MakeSyntheticShow(params);
  if (!show) {
    std::fprintf(stderr, "synthetic show: %s\n", show.error().message.c_str());
    std::exit(1);
  }
  return std::make_shared<const swan::Show>(std::move(*show));
}

// Show times spread over the formation, each frame a new time (never a cached frame).
double ScrubTime(int i, int frames) {
  return kShowDurationS * (0.2 + 0.6 * static_cast<double>(i) / std::max(1, frames - 1));
}

ScrubResult MeasureScrub(ShowView& view, int drones, int frames) {
  ScrubResult result;
  result.drones = drones;
  view.SetShows(Synthetic(drones), nullptr);
  view.SetCameraPreset(swan::render::CameraPreset::kAudience);
  double draw_total = 0.0;
  int draws = 0;
  auto connection = QObject::connect(&view, &ShowView::frameDrawn, [&](double seconds) {
    draw_total += seconds;
    ++draws;
  });
  for (int i = 0; i < kWarmupFrames; ++i) {
    view.SetTime(ScrubTime(i, kWarmupFrames));
    view.repaint();
  }
  QCoreApplication::processEvents();
  draw_total = 0.0;
  draws = 0;
  QElapsedTimer clock;
  clock.start();
  for (int i = 0; i < frames; ++i) {
    view.SetTime(ScrubTime(i, frames));
    view.repaint();
    view.makeCurrent();
    view.context()->functions()->glFinish();
  }
  const double on_screen_s = static_cast<double>(clock.nsecsElapsed()) * 1e-9;
  result.on_screen_ms = 1000.0 * on_screen_s / frames;
  result.on_screen_fps = frames / on_screen_s;
  result.draw_ms = draws > 0 ? 1000.0 * draw_total / draws : 0.0;

  clock.restart();
  for (int i = 0; i < frames; ++i) {
    view.SetTime(ScrubTime(frames - 1 - i, frames));
    const QImage image = view.grabFramebuffer();
    if (image.isNull()) {
      std::fprintf(stderr, "grabFramebuffer returned no image\n");
      std::exit(1);
    }
  }
  const double read_back_s = static_cast<double>(clock.nsecsElapsed()) * 1e-9;
  result.read_back_ms = 1000.0 * read_back_s / frames;
  result.read_back_fps = frames / read_back_s;
  QObject::disconnect(connection);
  return result;
}

struct LoadResult {
  double load_s = 0.0;
  double first_frame_s = 0.0;
};

LoadResult MeasureLoad(ShowView& view, int drones) {
  QTemporaryDir dir;
  swan::ShowPlan plan;
  plan.show = *Synthetic(drones);
  plan.metres_per_pixel = 0.01;
  const std::filesystem::path plan_dir = swan::ui::ToPath(dir.filePath(QStringLiteral("plan")));
  if (auto saved = swan::SaveShowPlan(plan, plan_dir); !saved) {
    std::fprintf(stderr, "SaveShowPlan: %s\n", saved.error().message.c_str());
    std::exit(1);
  }
  view.SetShows(nullptr, nullptr);
  view.repaint();
  swan::pipeline::StageReport report;
  report.stage = "plan";
  report.status = swan::pipeline::StageStatus::kCacheHit;
  report.dir = plan_dir;
  QElapsedTimer clock;
  clock.start();
  auto artifacts = swan::ui::LoadProjectArtifacts({report});
  if (!artifacts) {
    std::fprintf(stderr, "LoadProjectArtifacts: %s\n", artifacts.error().message.c_str());
    std::exit(1);
  }
  LoadResult result;
  result.load_s = static_cast<double>(clock.nsecsElapsed()) * 1e-9;
  view.SetShows(artifacts->plan, nullptr);
  view.SetTime(0.5 * artifacts->plan->duration_s);
  view.repaint();
  view.makeCurrent();
  view.context()->functions()->glFinish();
  result.first_frame_s = static_cast<double>(clock.nsecsElapsed()) * 1e-9;
  return result;
}

// A `plan` stage for the bench registry: writes the formation benchmark plan as its artifact.
swan::pipeline::StageDefinition BenchPlanStage(int drones) {
  swan::pipeline::StageDefinition stage;
  stage.name = "plan";
  stage.title = "Benchmark plan";
  stage.doc = "The formation benchmark plan of core/safety/synthetic_plans.h";
  stage.backends = {swan::pipeline::StageBackend{
      "formation", "", 1,
      [drones](const swan::pipeline::StageContext& ctx)
          -> swan::Expected<swan::pipeline::StageOutcome> {
        const swan::ShowPlan plan = swan::safety::FormationBenchmarkPlan(drones);
        if (auto saved = swan::SaveShowPlan(plan, ctx.output_dir, ctx.progress); !saved) {
          return tl::unexpected(saved.error());
        }
        return swan::pipeline::StageOutcome{};
      },
      {}}};
  return stage;
}

struct SafetyResult {
  int drones = 0;
  double observed_s = 0.0;
  // First half of the observation: the view idle; second half: the view playing the show.
  double max_gap_idle_ms = 0.0;
  // The same timer before the run starts: what the machine's own load costs the event loop.
  double max_gap_baseline_ms = 0.0;
  double max_gap_playing_ms = 0.0;
  double mean_gap_ms = 0.0;
  int ticks = 0;
  double cancel_latency_s = -1.0;
  bool finished = false;
  QString error;
  double redraw_fps = 0.0;
};

SafetyResult MeasureSafetyStall(ShowView& view, int drones, double seconds) {
  SafetyResult result;
  result.drones = drones;
  swan::pipeline::StageRegistry registry;
  if (auto ok = registry.Add(BenchPlanStage(drones)); !ok) std::exit(1);
  if (auto ok = registry.Add(swan::safety::SafetyStageDefinition()); !ok) {
    std::fprintf(stderr, "safety stage: %s\n", ok.error().message.c_str());
    std::exit(1);
  }
  QTemporaryDir dir;
  auto project =
      swan::pipeline::Project::Create(registry, swan::ui::ToPath(dir.path()), {});
  if (!project) {
    std::fprintf(stderr, "project: %s\n", project.error().message.c_str());
    std::exit(1);
  }
  // The plan first (not measured), so the measured run is the safety filter alone.
  swan::pipeline::PipelineObserver silent;
  swan::pipeline::RunRequest plan_only;
  plan_only.to = "plan";
  if (auto ran = swan::pipeline::RunPipeline(registry, *project, plan_only, silent); !ran) {
    std::fprintf(stderr, "plan: %s\n", ran.error().message.c_str());
    std::exit(1);
  }

  // In the second half the view plays the show, as a user previewing while the filter runs would.
  view.SetShows(Synthetic(2000), nullptr);
  swan::ui::ShowTimeline timeline;
  swan::ui::ShowPhases phases;
  phases.duration_s = kShowDurationS;
  timeline.SetShow(phases);
  QObject::connect(&timeline, &swan::ui::ShowTimeline::timeChanged, &view, &ShowView::SetTime);
  timeline.SetLoop(true);
  int redraws = 0;
  auto counter = QObject::connect(&view, &ShowView::frameDrawn, [&redraws] { ++redraws; });

  swan::ui::PipelineRunner runner;
  QEventLoop loop;
  QObject::connect(&runner, &swan::ui::PipelineRunner::runSucceeded, &loop, [&] {
    result.finished = true;
    loop.quit();
  });
  QObject::connect(&runner, &swan::ui::PipelineRunner::runCancelled, &loop, [&] { loop.quit(); });
  QObject::connect(&runner, &swan::ui::PipelineRunner::runFailed, &loop,
                   [&](const QString& stage, const QString& message) {
                     result.error = stage + QStringLiteral(": ") + message;
                     loop.quit();
                   });
  QElapsedTimer since_tick;
  double gap_total_ms = 0.0;
  QTimer ticker;
  ticker.setTimerType(Qt::PreciseTimer);
  ticker.setInterval(kGapTimerMs);
  QObject::connect(&ticker, &QTimer::timeout, [&] {
    const double gap_ms = static_cast<double>(since_tick.nsecsElapsed()) * 1e-6;
    since_tick.restart();
    double& max_gap = timeline.IsPlaying() ? result.max_gap_playing_ms : result.max_gap_idle_ms;
    max_gap = std::max(max_gap, gap_ms);
    gap_total_ms += gap_ms;
    ++result.ticks;
  });
  QTimer stop;
  stop.setSingleShot(true);
  stop.setInterval(static_cast<int>(seconds * 1000.0));
  QObject::connect(&stop, &QTimer::timeout, &runner, [&] {
    timeline.SetPlaying(false);
    runner.Cancel();
  });
  QTimer play;
  play.setSingleShot(true);
  play.setInterval(static_cast<int>(seconds * 500.0));
  QObject::connect(&play, &QTimer::timeout, &timeline, [&] { timeline.SetPlaying(true); });

  // Baseline: the timer alone for a while, nothing running.
  {
    QElapsedTimer last;
    QTimer baseline;
    baseline.setTimerType(Qt::PreciseTimer);
    baseline.setInterval(kGapTimerMs);
    QObject::connect(&baseline, &QTimer::timeout, [&] {
      result.max_gap_baseline_ms = std::max(
          result.max_gap_baseline_ms, static_cast<double>(last.nsecsElapsed()) * 1e-6);
      last.restart();
    });
    QEventLoop wait;
    QTimer::singleShot(kBaselineMs, &wait, &QEventLoop::quit);
    last.start();
    baseline.start();
    wait.exec();
  }

  swan::pipeline::RunRequest request;
  request.to = "safety";
  QElapsedTimer clock;
  clock.start();
  since_tick.start();
  ticker.start();
  stop.start();
  play.start();
  runner.Start(registry, *project, request);
  loop.exec();
  ticker.stop();
  timeline.SetPlaying(false);
  result.observed_s = static_cast<double>(clock.nsecsElapsed()) * 1e-9;
  result.mean_gap_ms = result.ticks > 0 ? gap_total_ms / result.ticks : 0.0;
  result.cancel_latency_s = runner.LastCancelLatencyS();
  result.redraw_fps = redraws / result.observed_s;
  QObject::disconnect(counter);
  runner.WaitForWorker();
  return result;
}

}  // namespace

int main(int argc, char** argv) {
  // Each figure is printed as soon as it is measured.
  std::setvbuf(stdout, nullptr, _IOLBF, 0);
  // SWAN_BENCH_SWAP_INTERVAL=0 measures without waiting for the display's refresh.
  if (const char* swap = std::getenv("SWAN_BENCH_SWAP_INTERVAL")) {
    QSurfaceFormat format = QSurfaceFormat::defaultFormat();
    format.setSwapInterval(std::atoi(swap));
    QSurfaceFormat::setDefaultFormat(format);
  }
  QApplication app(argc, argv);
  QApplication::setApplicationName(QStringLiteral("swan_studio_bench"));
  QCommandLineParser parser;
  parser.setApplicationDescription(QStringLiteral("SWAN Studio window speed figures"));
  parser.addHelpOption();
  const QCommandLineOption json_option(QStringLiteral("json"), QStringLiteral("JSON output"));
  const QCommandLineOption drones_option(QStringLiteral("drones"),
                                         QStringLiteral("Scrubbed show sizes, comma-separated"),
                                         QStringLiteral("N,..."), QStringLiteral("2000,10000"));
  const QCommandLineOption frames_option(QStringLiteral("frames"),
                                         QStringLiteral("Measured redraws per figure"),
                                         QStringLiteral("N"), QStringLiteral("240"));
  const QCommandLineOption safety_drones_option(
      QStringLiteral("safety-drones"), QStringLiteral("Drones of the safety run (0: skip)"),
      QStringLiteral("N"), QStringLiteral("2000"));
  const QCommandLineOption safety_seconds_option(
      QStringLiteral("safety-seconds"),
      QStringLiteral("Seconds of the safety run to observe before cancelling"),
      QStringLiteral("S"), QStringLiteral("30"));
  parser.addOptions(
      {json_option, drones_option, frames_option, safety_drones_option, safety_seconds_option});
  parser.process(app);
  const int frames = std::max(1, parser.value(frames_option).toInt());

  ShowView view;
  view.setFixedSize(kViewWidth, kViewHeight);
  view.show();
  QElapsedTimer wait;
  wait.start();
  while (!view.isValid() && wait.elapsed() < 10000) QCoreApplication::processEvents();
  QCoreApplication::processEvents();
  if (!view.GlError().isEmpty() || !view.isValid()) {
    std::fprintf(stderr, "the show view has no GL context: %s\n", qPrintable(view.GlError()));
    return 77;
  }

  QJsonObject out;
  out[QStringLiteral("renderer")] = view.RendererName();
  out[QStringLiteral("view")] = QStringLiteral("%1x%2").arg(kViewWidth).arg(kViewHeight);
  QJsonArray scrubs;
  for (const QString& n : parser.value(drones_option).split(QLatin1Char(','), Qt::SkipEmptyParts)) {
    const ScrubResult r = MeasureScrub(view, n.toInt(), frames);
    scrubs.append(QJsonObject{{QStringLiteral("drones"), r.drones},
                              {QStringLiteral("on_screen_fps"), r.on_screen_fps},
                              {QStringLiteral("on_screen_ms_per_redraw"), r.on_screen_ms},
                              {QStringLiteral("read_back_fps"), r.read_back_fps},
                              {QStringLiteral("read_back_ms_per_redraw"), r.read_back_ms},
                              {QStringLiteral("paint_gl_ms"), r.draw_ms}});
    if (!parser.isSet(json_option)) {
      std::printf("scrub %5d drones at %dx%d: %6.1f fps on screen (%.2f ms), %6.1f fps read back "
                  "(%.2f ms), paintGL %.2f ms\n",
                  r.drones, kViewWidth, kViewHeight, r.on_screen_fps, r.on_screen_ms,
                  r.read_back_fps, r.read_back_ms, r.draw_ms);
    }
  }
  out[QStringLiteral("scrub")] = scrubs;
  const LoadResult load = MeasureLoad(view, 2000);
  out[QStringLiteral("load_2000_show_s")] = load.load_s;
  out[QStringLiteral("load_2000_show_first_frame_s")] = load.first_frame_s;
  if (!parser.isSet(json_option)) {
    std::printf("load a 2000-drone show artifact: %.3f s (first frame drawn at %.3f s)\n",
                load.load_s, load.first_frame_s);
  }
  const int safety_drones = parser.value(safety_drones_option).toInt();
  if (safety_drones > 0) {
    const SafetyResult s =
        MeasureSafetyStall(view, safety_drones, parser.value(safety_seconds_option).toDouble());
    out[QStringLiteral("safety")] =
        QJsonObject{{QStringLiteral("drones"), s.drones},
                    {QStringLiteral("observed_s"), s.observed_s},
                    {QStringLiteral("max_event_loop_gap_before_run_ms"), s.max_gap_baseline_ms},
                    {QStringLiteral("max_event_loop_gap_idle_view_ms"), s.max_gap_idle_ms},
                    {QStringLiteral("max_event_loop_gap_playing_view_ms"), s.max_gap_playing_ms},
                    {QStringLiteral("mean_event_loop_gap_ms"), s.mean_gap_ms},
                    {QStringLiteral("timer_ticks"), s.ticks},
                    {QStringLiteral("view_redraw_fps_meanwhile"), s.redraw_fps},
                    {QStringLiteral("finished"), s.finished},
                    {QStringLiteral("cancel_latency_s"), s.cancel_latency_s},
                    {QStringLiteral("error"), s.error}};
    if (!parser.isSet(json_option)) {
      std::printf("safety filter, %d drones, observed %.1f s%s: longest event-loop gap %.1f ms "
                  "with the view idle, %.1f ms while it plays (mean %.2f ms over %d ticks of a "
                  "%d ms timer; %.1f ms before the run), view %.1f fps meanwhile, cancel took "
                  "%.3f s%s%s\n",
                  s.drones, s.observed_s, s.finished ? " (finished)" : "", s.max_gap_idle_ms,
                  s.max_gap_playing_ms, s.mean_gap_ms, s.ticks, kGapTimerMs, s.max_gap_baseline_ms,
                  s.redraw_fps,
                  s.cancel_latency_s,
                  s.error.isEmpty() ? "" : ", error: ", qPrintable(s.error));
    }
  }
  if (parser.isSet(json_option)) {
    std::printf("%s\n", QJsonDocument(out).toJson(QJsonDocument::Indented).constData());
  }
  return 0;
}
