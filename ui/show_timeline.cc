#include "ui/show_timeline.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <utility>

namespace swan::ui {
namespace {

// Playback advances on a ~60 Hz tick by the real time elapsed, so the show plays at its speed
// whatever the redraw costs.
constexpr int kTickMs = 16;

}  // namespace

ShowPhases ComputeShowPhases(const Show& show) {
  ShowPhases phases;
  phases.duration_s = std::max(0.0, show.duration_s);
  double formation_begin = std::numeric_limits<double>::infinity();
  double formation_end = -std::numeric_limits<double>::infinity();
  double takeoff_begin = std::numeric_limits<double>::infinity();
  double landing_end = -std::numeric_limits<double>::infinity();
  for (const DroneTrack& drone : show.drones) {
    for (const PhaseSpan& span : drone.phases) {
      switch (span.phase) {
        case FlightPhase::kActive:
          formation_begin = std::min(formation_begin, span.begin_s);
          formation_end = std::max(formation_end, span.end_s);
          break;
        case FlightPhase::kTakeoff:
          takeoff_begin = std::min(takeoff_begin, span.begin_s);
          break;
        case FlightPhase::kLanding:
          landing_end = std::max(landing_end, span.end_s);
          break;
        default:
          break;
      }
    }
  }
  if (!(formation_end > formation_begin)) return phases;
  phases.formation_begin_s = formation_begin;
  phases.formation_end_s = formation_end;
  phases.takeoff_begin_s = std::min(takeoff_begin, formation_begin);
  phases.landing_end_s = std::max(landing_end, formation_end);
  return phases;
}

double SourceVideoTimeAt(const ShowPhases& phases, double show_time_s, double clip_duration_s) {
  if (!phases.HasFormation() || !(clip_duration_s > 0.0)) return 0.0;
  if (!phases.time_map.empty() && phases.video_fps > 0.0) {
    return std::clamp(TimeMapFrameAt(phases.time_map, show_time_s) / phases.video_fps, 0.0,
                      clip_duration_s);
  }
  const double u = (show_time_s - phases.formation_begin_s) /
                   (phases.formation_end_s - phases.formation_begin_s);
  return std::clamp(u, 0.0, 1.0) * clip_duration_s;
}

ShowTimeline::ShowTimeline(QObject* parent) : QObject(parent) {
  tick_.setInterval(kTickMs);
  tick_.setTimerType(Qt::PreciseTimer);
  connect(&tick_, &QTimer::timeout, this, &ShowTimeline::Tick);
}

void ShowTimeline::SetShow(const ShowPhases& phases) {
  phases_ = phases;
  Q_EMIT showChanged();
  if (phases_.duration_s <= 0.0) SetPlaying(false);
  const double clamped = std::clamp(time_s_, 0.0, phases_.duration_s);
  if (clamped != time_s_) {
    time_s_ = clamped;
  }
  Q_EMIT timeChanged(time_s_);
}

void ShowTimeline::SetTime(double time_s) {
  const double clamped = std::clamp(time_s, 0.0, phases_.duration_s);
  if (clamped == time_s_) return;
  time_s_ = clamped;
  Q_EMIT timeChanged(time_s_);
}

void ShowTimeline::StepFrames(int frames) {
  SetPlaying(false);
  SetTime(time_s_ + frames * kFrameStepS);
}

void ShowTimeline::SetPlaying(bool playing) {
  if (playing && phases_.duration_s <= 0.0) playing = false;
  if (playing == playing_) return;
  playing_ = playing;
  if (playing_) {
    // Play from the start again when parked at the end.
    if (time_s_ >= phases_.duration_s) SetTime(0.0);
    clock_.start();
    tick_.start();
  } else {
    tick_.stop();
  }
  Q_EMIT playingChanged(playing_);
}

void ShowTimeline::SetSpeed(double speed) {
  const double clamped = std::clamp(speed, kMinSpeed, kMaxSpeed);
  if (clamped == speed_) return;
  speed_ = clamped;
  Q_EMIT speedChanged(speed_);
}

void ShowTimeline::SetLoop(bool loop) {
  if (loop == loop_) return;
  loop_ = loop;
  Q_EMIT loopChanged(loop_);
}

void ShowTimeline::SetMarkers(std::vector<TimelineMarker> markers) {
  markers_ = std::move(markers);
  std::sort(markers_.begin(), markers_.end(),
            [](const TimelineMarker& a, const TimelineMarker& b) { return a.time_s < b.time_s; });
  Q_EMIT markersChanged();
}

void ShowTimeline::Tick() {
  const double elapsed_s = static_cast<double>(clock_.restart()) / 1000.0;
  double next = time_s_ + elapsed_s * speed_;
  if (next >= phases_.duration_s) {
    if (loop_ && phases_.duration_s > 0.0) {
      next = std::fmod(next, phases_.duration_s);
    } else {
      SetTime(phases_.duration_s);
      SetPlaying(false);
      return;
    }
  }
  SetTime(next);
}

}  // namespace swan::ui
