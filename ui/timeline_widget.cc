#include "ui/timeline_widget.h"

#include <QCheckBox>
#include <QComboBox>
#include <QHBoxLayout>
#include <QHelpEvent>
#include <QLabel>
#include <QMouseEvent>
#include <QPainter>
#include <QToolButton>
#include <QToolTip>
#include <QVBoxLayout>
#include <algorithm>
#include <array>
#include <cmath>

#include "ui/show_timeline.h"

namespace swan::ui {
namespace {

constexpr int kBarMargin = 8;
constexpr int kBarHeight = 34;
constexpr int kMarkerHitPx = 4;
constexpr std::array<double, 8> kSpeeds = {0.25, 0.5, 1.0, 1.5, 2.0, 3.0, 4.0, 8.0};

QString TimeText(double seconds) {
  const int minutes = static_cast<int>(seconds / 60.0);
  const double rest = seconds - 60.0 * minutes;
  return QStringLiteral("%1:%2").arg(minutes).arg(rest, 5, 'f', 2, QLatin1Char('0'));
}

}  // namespace

TimelineBar::TimelineBar(ShowTimeline* timeline, QWidget* parent)
    : QWidget(parent), timeline_(timeline) {
  setObjectName(QStringLiteral("timeline_bar"));
  setToolTip(tr("Click or drag to scrub. Blue: takeoff, green: formation, orange: landing; "
                "yellow ticks: warnings, red: the certificate's closest approach."));
  setMouseTracking(true);
  setSizePolicy(QSizePolicy::Expanding, QSizePolicy::Fixed);
  connect(timeline_, &ShowTimeline::timeChanged, this, qOverload<>(&QWidget::update));
  connect(timeline_, &ShowTimeline::showChanged, this, qOverload<>(&QWidget::update));
  connect(timeline_, &ShowTimeline::markersChanged, this, qOverload<>(&QWidget::update));
}

QSize TimelineBar::sizeHint() const { return {600, kBarHeight}; }
QSize TimelineBar::minimumSizeHint() const { return {120, kBarHeight}; }

double TimelineBar::TimeAtX(int x) const {
  const int span = std::max(1, width() - 2 * kBarMargin);
  const double u = std::clamp(static_cast<double>(x - kBarMargin) / span, 0.0, 1.0);
  return u * timeline_->DurationS();
}

int TimelineBar::XAtTime(double time_s) const {
  const double duration = timeline_->DurationS();
  const double u = duration > 0.0 ? std::clamp(time_s / duration, 0.0, 1.0) : 0.0;
  return kBarMargin + static_cast<int>(std::lround(u * (width() - 2 * kBarMargin)));
}

void TimelineBar::paintEvent(QPaintEvent* /*event*/) {
  QPainter painter(this);
  painter.setRenderHint(QPainter::Antialiasing, true);
  const QRect track(kBarMargin, 8, width() - 2 * kBarMargin, height() - 16);
  painter.fillRect(track, QColor(40, 44, 52));
  const ShowPhases& phases = timeline_->Phases();
  if (timeline_->DurationS() > 0.0 && phases.HasFormation()) {
    QFont small = font();
    small.setPointSizeF(small.pointSizeF() * 0.8);
    painter.setFont(small);
    const QFontMetrics metrics(small);
    const auto band = [&](double from, double to, const QColor& colour, const QString& name) {
      const int x0 = XAtTime(from);
      const int x1 = XAtTime(to);
      if (x1 <= x0) return;
      const QRect area(x0, track.top(), x1 - x0, track.height());
      painter.fillRect(area, colour);
      // The phase's name where it fits.
      if (metrics.horizontalAdvance(name) + 6 < area.width()) {
        painter.setPen(QColor(235, 238, 245));
        painter.drawText(area, Qt::AlignCenter, name);
      }
    };
    band(phases.takeoff_begin_s, phases.formation_begin_s, QColor(70, 110, 170), tr("takeoff"));
    band(phases.formation_begin_s, phases.formation_end_s, QColor(60, 140, 90), tr("formation"));
    band(phases.formation_end_s, phases.landing_end_s, QColor(170, 120, 60), tr("landing"));
  }
  for (const TimelineMarker& marker : timeline_->Markers()) {
    const int x = XAtTime(marker.time_s);
    if (marker.kind == MarkerKind::kClosestApproach) {
      painter.setPen(Qt::NoPen);
      painter.setBrush(QColor(235, 70, 70));
      const std::array<QPoint, 3> triangle = {QPoint(x - 5, 0), QPoint(x + 5, 0), QPoint(x, 8)};
      painter.drawPolygon(triangle.data(), static_cast<int>(triangle.size()));
      painter.setPen(QPen(QColor(235, 70, 70), 1));
      painter.drawLine(x, track.top(), x, track.bottom());
    } else {
      painter.setPen(QPen(QColor(240, 200, 60), 2));
      painter.drawLine(x, track.bottom() - 6, x, height() - 1);
    }
  }
  const int x = XAtTime(timeline_->TimeS());
  painter.setPen(QPen(QColor(245, 245, 250), 2));
  painter.drawLine(x, 2, x, height() - 2);
}

void TimelineBar::mousePressEvent(QMouseEvent* event) {
  if (event->button() == Qt::LeftButton) {
    timeline_->SetTime(TimeAtX(event->position().toPoint().x()));
  }
}

void TimelineBar::mouseMoveEvent(QMouseEvent* event) {
  if (event->buttons() & Qt::LeftButton) {
    timeline_->SetTime(TimeAtX(event->position().toPoint().x()));
  }
}

bool TimelineBar::event(QEvent* event) {
  if (event->type() == QEvent::ToolTip) {
    const auto* help = static_cast<QHelpEvent*>(event);
    for (const TimelineMarker& marker : timeline_->Markers()) {
      if (std::abs(XAtTime(marker.time_s) - help->pos().x()) <= kMarkerHitPx) {
        QToolTip::showText(help->globalPos(),
                           QStringLiteral("%1 s: %2").arg(marker.time_s, 0, 'f', 2).arg(marker.text),
                           this);
        return true;
      }
    }
  }
  return QWidget::event(event);
}

TimelineWidget::TimelineWidget(ShowTimeline* timeline, QWidget* parent)
    : QWidget(parent), timeline_(timeline) {
  setObjectName(QStringLiteral("timeline"));
  bar_ = new TimelineBar(timeline_, this);

  auto make_button = [this](const QString& name, const QString& text, const QString& tip) {
    auto* button = new QToolButton(this);
    button->setObjectName(name);
    button->setText(text);
    button->setToolTip(tip);
    button->setFocusPolicy(Qt::NoFocus);
    return button;
  };
  QToolButton* back = make_button(QStringLiteral("step_back"), QStringLiteral("\u25c0|"),
                                  tr("One frame back (Left)"));
  play_ = make_button(QStringLiteral("play"), QStringLiteral("\u25b6"), tr("Play / pause (Space)"));
  QToolButton* forward = make_button(QStringLiteral("step_forward"), QStringLiteral("|\u25b6"),
                                     tr("One frame forward (Right)"));
  connect(back, &QToolButton::clicked, timeline_, [this] { timeline_->StepFrames(-1); });
  connect(forward, &QToolButton::clicked, timeline_, [this] { timeline_->StepFrames(1); });
  connect(play_, &QToolButton::clicked, timeline_, &ShowTimeline::TogglePlaying);

  speed_ = new QComboBox(this);
  speed_->setObjectName(QStringLiteral("speed"));
  speed_->setToolTip(tr("Playback speed"));
  speed_->setFocusPolicy(Qt::NoFocus);
  for (double speed : kSpeeds) speed_->addItem(QStringLiteral("%1\u00d7").arg(speed), speed);
  speed_->setCurrentIndex(2);
  connect(speed_, &QComboBox::currentIndexChanged, timeline_,
          [this](int index) { timeline_->SetSpeed(speed_->itemData(index).toDouble()); });
  loop_ = new QCheckBox(tr("Loop"), this);
  loop_->setObjectName(QStringLiteral("loop"));
  loop_->setFocusPolicy(Qt::NoFocus);
  connect(loop_, &QCheckBox::toggled, timeline_, &ShowTimeline::SetLoop);

  readout_ = new QLabel(this);
  readout_->setObjectName(QStringLiteral("time_readout"));
  readout_->setMinimumWidth(130);
  readout_->setAlignment(Qt::AlignRight | Qt::AlignVCenter);
  QFont mono = readout_->font();
  mono.setStyleHint(QFont::Monospace);
  mono.setFamily(QStringLiteral("monospace"));
  readout_->setFont(mono);

  auto* controls = new QHBoxLayout;
  controls->setContentsMargins(0, 0, 0, 0);
  controls->addWidget(back);
  controls->addWidget(play_);
  controls->addWidget(forward);
  controls->addWidget(speed_);
  controls->addWidget(loop_);
  controls->addStretch(1);
  controls->addWidget(readout_);

  auto* layout = new QVBoxLayout(this);
  layout->setContentsMargins(4, 2, 4, 2);
  layout->setSpacing(2);
  layout->addWidget(bar_);
  layout->addLayout(controls);

  connect(timeline_, &ShowTimeline::timeChanged, this, &TimelineWidget::UpdateReadout);
  connect(timeline_, &ShowTimeline::showChanged, this, &TimelineWidget::UpdateReadout);
  connect(timeline_, &ShowTimeline::playingChanged, this, [this](bool playing) {
    play_->setText(playing ? QStringLiteral("\u275a\u275a") : QStringLiteral("\u25b6"));
  });
  connect(timeline_, &ShowTimeline::speedChanged, this, [this](double speed) {
    for (int i = 0; i < speed_->count(); ++i) {
      if (speed_->itemData(i).toDouble() == speed) {
        speed_->setCurrentIndex(i);
        return;
      }
    }
  });
  connect(timeline_, &ShowTimeline::loopChanged, loop_, &QCheckBox::setChecked);
  UpdateReadout();
}

void TimelineWidget::UpdateReadout() {
  readout_->setText(QStringLiteral("%1 / %2").arg(TimeText(timeline_->TimeS()),
                                                  TimeText(timeline_->DurationS())));
}

}  // namespace swan::ui
