#include "ui/stage_item_delegate.h"

#include <QApplication>
#include <QFontMetrics>
#include <QPainter>
#include <QStyle>

#include "ui/stage_list_model.h"

namespace swan::ui {
namespace {

constexpr int kPadding = 6;
constexpr double kSummaryScale = 0.85;

QFont TitleFont(const QFont& base, bool is_project) {
  QFont font = base;
  font.setBold(is_project);
  return font;
}

QFont SummaryFont(const QFont& base) {
  QFont font = base;
  font.setPointSizeF(base.pointSizeF() * kSummaryScale);
  return font;
}

}  // namespace

void StageItemDelegate::paint(QPainter* painter, const QStyleOptionViewItem& option,
                              const QModelIndex& index) const {
  QStyleOptionViewItem opt = option;
  initStyleOption(&opt, index);
  const QString title = opt.text;
  opt.text.clear();
  const QWidget* widget = opt.widget;
  QStyle* style = widget ? widget->style() : QApplication::style();
  // Background, selection and focus as the platform style draws them.
  style->drawControl(QStyle::CE_ItemViewItem, &opt, painter, widget);

  const bool selected = (opt.state & QStyle::State_Selected) != 0;
  const bool available = index.data(StageListModel::kIsAvailableRole).toBool();
  const bool is_project = index.data(StageListModel::kIsProjectRole).toBool();
  const QPalette::ColorGroup group =
      (opt.state & QStyle::State_Enabled) ? QPalette::Normal : QPalette::Disabled;
  QColor title_color =
      opt.palette.color(group, selected ? QPalette::HighlightedText : QPalette::Text);
  QColor summary_color =
      selected ? title_color : opt.palette.color(group, QPalette::PlaceholderText);
  if (!available && !selected) title_color = summary_color;

  const QRect area = opt.rect.adjusted(kPadding, kPadding / 2, -kPadding, -kPadding / 2);
  const QFont title_font = TitleFont(opt.font, is_project);
  const QFont summary_font = SummaryFont(opt.font);
  const QFontMetrics title_metrics(title_font);
  const QFontMetrics summary_metrics(summary_font);

  painter->save();
  painter->setFont(title_font);
  painter->setPen(title_color);
  const QRect title_rect(area.left(), area.top(), area.width(), title_metrics.height());
  painter->drawText(title_rect, Qt::AlignLeft | Qt::AlignVCenter,
                    title_metrics.elidedText(title, Qt::ElideRight, area.width()));
  painter->setFont(summary_font);
  painter->setPen(summary_color);
  const QRect summary_rect(area.left(), title_rect.bottom() + 1, area.width(),
                           summary_metrics.height());
  const QString summary = index.data(StageListModel::kSummaryRole).toString();
  painter->drawText(summary_rect, Qt::AlignLeft | Qt::AlignVCenter,
                    summary_metrics.elidedText(summary, Qt::ElideRight, area.width()));
  painter->restore();
}

QSize StageItemDelegate::sizeHint(const QStyleOptionViewItem& option,
                                  const QModelIndex& index) const {
  const bool is_project = index.data(StageListModel::kIsProjectRole).toBool();
  const QFontMetrics title_metrics(TitleFont(option.font, is_project));
  const QFontMetrics summary_metrics(SummaryFont(option.font));
  const int width =
      std::max(
          title_metrics.horizontalAdvance(index.data(Qt::DisplayRole).toString()),
          summary_metrics.horizontalAdvance(index.data(StageListModel::kSummaryRole).toString())) +
      2 * kPadding;
  return QSize(width, title_metrics.height() + summary_metrics.height() + 1 + kPadding);
}

}  // namespace swan::ui
