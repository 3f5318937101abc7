#include "ui/source_video_view.h"

#include <QCheckBox>
#include <QHBoxLayout>
#include <QLabel>
#include <QPainter>
#include <QVBoxLayout>
#include <algorithm>
#include <cmath>

#include "core/model/artifact_io.h"
#include "ui/qt_adapter.h"

namespace swan::ui {
namespace {

constexpr double kPointRadiusPx = 2.5;
constexpr int kMaskAlpha = 110;

}  // namespace

SourceFrameWidget::SourceFrameWidget(QWidget* parent) : QWidget(parent) {
  setObjectName(QStringLiteral("source_frame"));
  setMinimumSize(160, 90);
  setSizePolicy(QSizePolicy::Expanding, QSizePolicy::Expanding);
}

void SourceFrameWidget::SetFrame(QImage frame, QImage mask, std::vector<QPointF> points,
                                 std::vector<QColor> colours) {
  frame_ = std::move(frame);
  mask_ = std::move(mask);
  points_ = std::move(points);
  colours_ = std::move(colours);
  update();
}

void SourceFrameWidget::paintEvent(QPaintEvent* /*event*/) {
  QPainter painter(this);
  painter.fillRect(rect(), QColor(18, 20, 26));
  if (frame_.isNull()) {
    painter.setPen(QColor(150, 156, 170));
    painter.drawText(rect(), Qt::AlignCenter | Qt::TextWordWrap,
                     tr("The source video appears here after Preview."));
    return;
  }
  const QSizeF scaled = QSizeF(frame_.size()).scaled(QSizeF(size()), Qt::KeepAspectRatio);
  const QRectF target((width() - scaled.width()) / 2.0, (height() - scaled.height()) / 2.0,
                      scaled.width(), scaled.height());
  painter.setRenderHint(QPainter::SmoothPixmapTransform, true);
  painter.drawImage(target, frame_);
  if (!mask_.isNull()) painter.drawImage(target, mask_);
  if (!points_.empty()) {
    painter.setRenderHint(QPainter::Antialiasing, true);
    const double sx = target.width() / frame_.width();
    const double sy = target.height() / frame_.height();
    painter.setPen(QPen(QColor(0, 0, 0, 160), 0.8));
    for (std::size_t i = 0; i < points_.size(); ++i) {
      painter.setBrush(colours_[i]);
      const QPointF p(target.left() + points_[i].x() * sx, target.top() + points_[i].y() * sy);
      painter.drawEllipse(p, kPointRadiusPx, kPointRadiusPx);
    }
  }
}

SourceVideoView::SourceVideoView(const ShowTimeline* timeline, QWidget* parent)
    : QWidget(parent), timeline_(timeline) {
  setObjectName(QStringLiteral("source_video"));
  frame_ = new SourceFrameWidget(this);
  caption_ = new QLabel(this);
  caption_->setObjectName(QStringLiteral("source_caption"));
  caption_->setSizePolicy(QSizePolicy::Ignored, QSizePolicy::Preferred);
  mask_toggle_ = new QCheckBox(tr("Mask"), this);
  mask_toggle_->setObjectName(QStringLiteral("show_mask"));
  mask_toggle_->setFocusPolicy(Qt::NoFocus);
  points_toggle_ = new QCheckBox(tr("Tracked points"), this);
  points_toggle_->setObjectName(QStringLiteral("show_points"));
  points_toggle_->setFocusPolicy(Qt::NoFocus);
  connect(mask_toggle_, &QCheckBox::toggled, this, [this] { Refresh(true); });
  connect(points_toggle_, &QCheckBox::toggled, this, [this] { Refresh(true); });

  auto* toggles = new QHBoxLayout;
  toggles->setContentsMargins(0, 0, 0, 0);
  toggles->addWidget(mask_toggle_);
  toggles->addWidget(points_toggle_);
  toggles->addStretch(1);
  auto* layout = new QVBoxLayout(this);
  layout->setContentsMargins(0, 0, 0, 0);
  layout->setSpacing(2);
  layout->addWidget(frame_, 1);
  layout->addWidget(caption_);
  layout->addLayout(toggles);

  connect(timeline_, &ShowTimeline::timeChanged, this, [this] { Refresh(false); });
  connect(timeline_, &ShowTimeline::showChanged, this, [this] { Refresh(true); });
  Refresh(true);
}

void SourceVideoView::SetSource(std::optional<SourceClip> clip, std::filesystem::path masks_dir,
                                std::shared_ptr<const TrackSet> tracks) {
  clip_ = std::move(clip);
  masks_dir_ = std::move(masks_dir);
  tracks_ = std::move(tracks);
  Refresh(true);
}

void SourceVideoView::Refresh(bool force) {
  mask_toggle_->setEnabled(!masks_dir_.empty());
  points_toggle_->setEnabled(tracks_ != nullptr);
  if (!clip_) {
    frame_index_ = -1;
    caption_->setText(tr("No source video yet"));
    frame_->SetFrame({}, {}, {}, {});
    return;
  }
  const double video_time_s =
      SourceVideoTimeAt(timeline_->Phases(), timeline_->TimeS(), clip_->DurationS());
  // Frame i shows video time i / fps; the end of the clip shows its last frame.
  const int index = std::clamp(static_cast<int>(std::floor(video_time_s * clip_->fps + 1e-9)), 0,
                               clip_->frame_count - 1);
  caption_->setText(tr("Source frame %1/%2, %3 s")
                        .arg(index + 1)
                        .arg(clip_->frame_count)
                        .arg(video_time_s, 0, 'f', 2));
  if (!force && index == frame_index_) return;
  frame_index_ = index;
  QImage frame(PathToQString(clip_->FramePath(index)));
  QImage mask;
  if (mask_toggle_->isChecked() && !masks_dir_.empty()) {
    const QImage raw(
        PathToQString(masks_dir_ / "masks" / internal::FrameFileName(index)));
    if (!raw.isNull()) {
      mask = QImage(raw.size(), QImage::Format_ARGB32);
      const QImage grey = raw.convertToFormat(QImage::Format_Grayscale8);
      for (int y = 0; y < grey.height(); ++y) {
        const uchar* in = grey.constScanLine(y);
        auto* out = reinterpret_cast<QRgb*>(mask.scanLine(y));
        for (int x = 0; x < grey.width(); ++x) {
          out[x] = in[x] > 127 ? qRgba(40, 220, 255, kMaskAlpha) : qRgba(0, 0, 0, 0);
        }
      }
    }
  }
  std::vector<QPointF> points;
  std::vector<QColor> colours;
  if (points_toggle_->isChecked() && tracks_) {
    for (const TrackSegment& segment : tracks_->segments) {
      if (!segment.IsActive(index)) continue;
      const int k = index - segment.start_frame;
      const auto& p = segment.positions_px[static_cast<std::size_t>(k)];
      const auto& c = segment.colours_rgb[static_cast<std::size_t>(k)];
      points.emplace_back(p.x(), p.y());
      colours.emplace_back(c[0], c[1], c[2]);
    }
  }
  frame_->SetFrame(std::move(frame), std::move(mask), std::move(points), std::move(colours));
}

}  // namespace swan::ui
