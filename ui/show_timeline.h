// The show timeline's view-model: the current show time, playback (play/pause, speed, loop,
// frame steps), the show's phases for shading, markers (warnings, the certificate's closest
// approach), and the one map from show time to source-video time.
//
// Units: seconds of show time. Widgets (timeline_widget.h) only display this model and forward
// the user's actions to it.
#pragma once

#include <QElapsedTimer>
#include <QObject>
#include <QString>
#include <QTimer>
#include <vector>

#include "core/model/show.h"
#include "core/model/show_plan.h"

namespace swan::ui {

// Where a show's phases lie in show time. The formation phase runs from the first drone's entry
// into formation (its first kActive span) to the last drone's exit from it (the end of the last
// kActive span); takeoff shading covers the first takeoff up to the formation, landing the
// formation's end up to the last landing. A show without active spans has an empty formation
// [0, 0] and takeoff_begin_s = landing_end_s = 0.
struct ShowPhases {
  double duration_s = 0.0;
  double takeoff_begin_s = 0.0;
  double formation_begin_s = 0.0;
  double formation_end_s = 0.0;
  double landing_end_s = 0.0;
  // The plan's time map and the source video's frame rate; when both are set, SourceVideoTimeAt
  // follows the map instead of the linear one.
  std::vector<TimeMapKnot> time_map;
  double video_fps = 0.0;

  [[nodiscard]] bool HasFormation() const { return formation_end_s > formation_begin_s; }
};

[[nodiscard]] ShowPhases ComputeShowPhases(const Show& show);

// The source-video time that the formation shows at show time `show_time_s`: the plan's time map
// (phases.time_map, frames over phases.video_fps) where the plan has one, else show time over
// the formation phase mapped linearly onto [0, clip_duration_s]; held at the clip's ends. Without
// a formation (or a clip of zero length) it is 0.
[[nodiscard]] double SourceVideoTimeAt(const ShowPhases& phases, double show_time_s,
                                       double clip_duration_s);

enum class MarkerKind { kWarning, kClosestApproach };

struct TimelineMarker {
  double time_s = 0.0;
  MarkerKind kind = MarkerKind::kWarning;
  QString text;
};

class ShowTimeline : public QObject {
  Q_OBJECT

 public:
  static constexpr double kMinSpeed = 0.25;
  static constexpr double kMaxSpeed = 8.0;
  // One frame step, the preview's frame period (30 frames per second).
  static constexpr double kFrameStepS = 1.0 / 30.0;

  explicit ShowTimeline(QObject* parent = nullptr);

  // A new show (or none: duration 0). Keeps the time where it is when it lies inside the show.
  void SetShow(const ShowPhases& phases);
  [[nodiscard]] const ShowPhases& Phases() const { return phases_; }
  [[nodiscard]] double DurationS() const { return phases_.duration_s; }

  [[nodiscard]] double TimeS() const { return time_s_; }
  // Clamped to [0, duration].
  void SetTime(double time_s);
  // Moves by `frames` frame steps (negative: back), clamped.
  void StepFrames(int frames);

  [[nodiscard]] bool IsPlaying() const { return playing_; }
  void SetPlaying(bool playing);
  void TogglePlaying() { SetPlaying(!playing_); }
  [[nodiscard]] double Speed() const { return speed_; }
  // Clamped to [kMinSpeed, kMaxSpeed].
  void SetSpeed(double speed);
  [[nodiscard]] bool Loops() const { return loop_; }
  void SetLoop(bool loop);

  void SetMarkers(std::vector<TimelineMarker> markers);
  [[nodiscard]] const std::vector<TimelineMarker>& Markers() const { return markers_; }

 Q_SIGNALS:
  void timeChanged(double time_s);
  void showChanged();
  void playingChanged(bool playing);
  void speedChanged(double speed);
  void loopChanged(bool loop);
  void markersChanged();

 private:
  void Tick();

  ShowPhases phases_;
  double time_s_ = 0.0;
  bool playing_ = false;
  double speed_ = 1.0;
  bool loop_ = false;
  std::vector<TimelineMarker> markers_;
  QTimer tick_;
  QElapsedTimer clock_;
};

}  // namespace swan::ui
