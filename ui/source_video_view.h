// The source video beside the 3D view: the frame of the reference clip that the formation depicts
// at the timeline's show time (SourceVideoTimeAt in show_timeline.h), with toggles for the
// segmentation mask and the tracked points drawn over it. Frames are read from the `video`
// artifact on demand (one decode per frame change).
#pragma once

#include <QImage>
#include <QWidget>
#include <memory>
#include <optional>

#include "core/model/track_set.h"
#include "ui/project_artifacts.h"
#include "ui/show_timeline.h"

class QCheckBox;
class QLabel;

namespace swan::ui {

class SourceFrameWidget : public QWidget {
  Q_OBJECT

 public:
  explicit SourceFrameWidget(QWidget* parent = nullptr);

  void SetFrame(QImage frame, QImage mask, std::vector<QPointF> points,
                std::vector<QColor> colours);
  [[nodiscard]] QSize sizeHint() const override { return {320, 180}; }
  [[nodiscard]] const QImage& Frame() const { return frame_; }

 protected:
  void paintEvent(QPaintEvent* event) override;

 private:
  QImage frame_;
  QImage mask_;
  std::vector<QPointF> points_;
  std::vector<QColor> colours_;
};

class SourceVideoView : public QWidget {
  Q_OBJECT

 public:
  explicit SourceVideoView(const ShowTimeline* timeline, QWidget* parent = nullptr);

  // The project's clip, masks and tracks (any may be missing).
  void SetSource(std::optional<SourceClip> clip, std::filesystem::path masks_dir,
                 std::shared_ptr<const TrackSet> tracks);
  // The video frame shown now (-1 without a clip).
  [[nodiscard]] int FrameIndex() const { return frame_index_; }
  [[nodiscard]] QCheckBox* MaskToggle() const { return mask_toggle_; }
  [[nodiscard]] QCheckBox* PointsToggle() const { return points_toggle_; }
  [[nodiscard]] SourceFrameWidget* FrameWidget() const { return frame_; }

 private:
  void Refresh(bool force);

  const ShowTimeline* timeline_;
  std::optional<SourceClip> clip_;
  std::filesystem::path masks_dir_;
  std::shared_ptr<const TrackSet> tracks_;
  int frame_index_ = -1;
  SourceFrameWidget* frame_ = nullptr;
  QLabel* caption_ = nullptr;
  QCheckBox* mask_toggle_ = nullptr;
  QCheckBox* points_toggle_ = nullptr;
};

}  // namespace swan::ui
