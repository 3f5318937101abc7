// The timeline under the 3D view: a scrub bar over the whole show with the takeoff, formation and
// landing phases shaded and markers for warnings and the certificate's closest approach, and the
// playback controls (play/pause, frame steps, speed 0.25-8x, loop, time readout). Display only:
// every action goes to the ShowTimeline view-model.
#pragma once

#include <QWidget>

class QCheckBox;
class QComboBox;
class QLabel;
class QToolButton;

namespace swan::ui {

class ShowTimeline;

// The scrub bar alone: click or drag to move the time.
class TimelineBar : public QWidget {
  Q_OBJECT

 public:
  explicit TimelineBar(ShowTimeline* timeline, QWidget* parent = nullptr);

  [[nodiscard]] QSize sizeHint() const override;
  [[nodiscard]] QSize minimumSizeHint() const override;
  // The show time under x (pixels in this widget), clamped to the show.
  [[nodiscard]] double TimeAtX(int x) const;
  [[nodiscard]] int XAtTime(double time_s) const;

 protected:
  void paintEvent(QPaintEvent* event) override;
  void mousePressEvent(QMouseEvent* event) override;
  void mouseMoveEvent(QMouseEvent* event) override;
  bool event(QEvent* event) override;

 private:
  ShowTimeline* timeline_;
};

class TimelineWidget : public QWidget {
  Q_OBJECT

 public:
  explicit TimelineWidget(ShowTimeline* timeline, QWidget* parent = nullptr);

  [[nodiscard]] TimelineBar* Bar() const { return bar_; }
  [[nodiscard]] QLabel* TimeReadout() const { return readout_; }

 private:
  void UpdateReadout();

  ShowTimeline* timeline_;
  TimelineBar* bar_ = nullptr;
  QToolButton* play_ = nullptr;
  QComboBox* speed_ = nullptr;
  QCheckBox* loop_ = nullptr;
  QLabel* readout_ = nullptr;
};

}  // namespace swan::ui
