// The timeline view-model and the show-time -> source-video-time map, over the synthetic show of
// render/show/synthetic_show.h (its phases are documented there: takeoff from 0.04 D, active from
// 0.2 D to 0.8 D, with late drones active from 0.5 D, landing until 0.95 D).
#include "ui/show_timeline.h"

#include <QElapsedTimer>
#include <QSignalSpy>
#include <QtTest>

#include "render/show/synthetic_show.h"
#include "tests/ui/ui_tests.h"

namespace swan::ui::testing {
namespace {

constexpr double kDurationS = 24.0;
// Phase boundaries are sampled at the synthetic show's path pieces.
constexpr double kPhaseToleranceS = 1e-6;
constexpr double kTimeToleranceS = 1e-12;

Show SyntheticShow() {
  render::SyntheticShowParams params;
  params.drone_count = 60;
  params.duration_s = kDurationS;
  auto show = render::MakeSyntheticShow(params);
  Q_ASSERT(show.has_value());
  return std::move(*show);
}

}  // namespace

class ShowTimelineTest : public QObject {
  Q_OBJECT

 private Q_SLOTS:
  void PhasesSpanTheFirstEntryIntoFormationToTheLastExit() {
    const ShowPhases phases = ComputeShowPhases(SyntheticShow());
    QCOMPARE(phases.duration_s, kDurationS);
    QVERIFY(phases.HasFormation());
    QVERIFY(std::abs(phases.formation_begin_s - 0.2 * kDurationS) < kPhaseToleranceS);
    QVERIFY(std::abs(phases.formation_end_s - 0.8 * kDurationS) < kPhaseToleranceS);
    QVERIFY(std::abs(phases.takeoff_begin_s - 0.04 * kDurationS) < kPhaseToleranceS);
    QVERIFY(std::abs(phases.landing_end_s - 0.95 * kDurationS) < kPhaseToleranceS);
  }

  void ShowTimeMapsLinearlyOntoTheClipOverTheFormationAndIsHeldOutsideIt() {
    ShowPhases phases;
    phases.duration_s = 30.0;
    phases.formation_begin_s = 10.0;
    phases.formation_end_s = 20.0;
    constexpr double kClipS = 5.0;
    QCOMPARE(SourceVideoTimeAt(phases, 0.0, kClipS), 0.0);
    QCOMPARE(SourceVideoTimeAt(phases, 10.0, kClipS), 0.0);
    QVERIFY(std::abs(SourceVideoTimeAt(phases, 12.5, kClipS) - 1.25) < kTimeToleranceS);
    QVERIFY(std::abs(SourceVideoTimeAt(phases, 15.0, kClipS) - 2.5) < kTimeToleranceS);
    QCOMPARE(SourceVideoTimeAt(phases, 20.0, kClipS), kClipS);
    QCOMPARE(SourceVideoTimeAt(phases, 29.0, kClipS), kClipS);
    // No formation, or no clip: the first frame.
    QCOMPARE(SourceVideoTimeAt(ShowPhases{}, 3.0, kClipS), 0.0);
    QCOMPARE(SourceVideoTimeAt(phases, 15.0, 0.0), 0.0);
  }

  void ThePlansTimeMapIsFollowedWhereItHasOne() {
    // A warp that plays frames 0-10 in 2 s and frames 10-20 in 8 s (4 x slower), at 4 fps.
    ShowPhases phases;
    phases.duration_s = 30.0;
    phases.formation_begin_s = 10.0;
    phases.formation_end_s = 20.0;
    phases.video_fps = 4.0;
    phases.time_map = {{10.0, 0.0}, {12.0, 10.0}, {20.0, 20.0}};
    constexpr double kClipS = 5.0;
    QCOMPARE(SourceVideoTimeAt(phases, 5.0, kClipS), 0.0);
    QVERIFY(std::abs(SourceVideoTimeAt(phases, 11.0, kClipS) - 5.0 / 4.0) < kTimeToleranceS);
    QVERIFY(std::abs(SourceVideoTimeAt(phases, 16.0, kClipS) - 15.0 / 4.0) < kTimeToleranceS);
    QCOMPARE(SourceVideoTimeAt(phases, 25.0, kClipS), kClipS);
  }

  void TimeIsClampedAndFrameStepsMoveByOneFrame() {
    ShowTimeline timeline;
    ShowPhases phases;
    phases.duration_s = 10.0;
    timeline.SetShow(phases);
    QSignalSpy changed(&timeline, &ShowTimeline::timeChanged);
    timeline.SetTime(-4.0);
    QCOMPARE(timeline.TimeS(), 0.0);
    timeline.SetTime(42.0);
    QCOMPARE(timeline.TimeS(), 10.0);
    timeline.SetTime(5.0);
    timeline.StepFrames(3);
    QVERIFY(std::abs(timeline.TimeS() - (5.0 + 3 * ShowTimeline::kFrameStepS)) < kTimeToleranceS);
    timeline.StepFrames(-3);
    QVERIFY(std::abs(timeline.TimeS() - 5.0) < kTimeToleranceS);
    QVERIFY(changed.count() >= 4);
    timeline.SetSpeed(100.0);
    QCOMPARE(timeline.Speed(), ShowTimeline::kMaxSpeed);
    timeline.SetSpeed(0.01);
    QCOMPARE(timeline.Speed(), ShowTimeline::kMinSpeed);
  }

  void PlayingAdvancesAtTheChosenSpeedAndStopsOrLoopsAtTheEnd() {
    ShowTimeline timeline;
    ShowPhases phases;
    phases.duration_s = 2.0;
    timeline.SetShow(phases);
    timeline.SetSpeed(4.0);
    QElapsedTimer clock;
    clock.start();
    timeline.SetPlaying(true);
    QTest::qWait(150);
    const double played_s = timeline.TimeS();
    const double wall_s = static_cast<double>(clock.elapsed()) / 1000.0;
    // At 4x, about four times the wall time passed in show time (ticks quantise it).
    QVERIFY2(played_s > 0.25 && played_s <= 4.0 * wall_s + 1e-9,
             qPrintable(QStringLiteral("%1 s in %2 s").arg(played_s).arg(wall_s)));
    QTRY_VERIFY_WITH_TIMEOUT(!timeline.IsPlaying(), 3000);
    QCOMPARE(timeline.TimeS(), 2.0);
    // Loop: playing on past the end starts over.
    timeline.SetLoop(true);
    timeline.SetPlaying(true);
    QTest::qWait(700);
    QVERIFY(timeline.IsPlaying());
    QVERIFY(timeline.TimeS() < 2.0);
    timeline.SetPlaying(false);
  }
};

int RunShowTimelineTests(int argc, char** argv) {
  ShowTimelineTest test;
  return QTest::qExec(&test, argc, argv);
}

}  // namespace swan::ui::testing

#include "show_timeline_test.moc"
