// Draws a stage list entry on two lines: the title, and below it in smaller, muted text the
// model's kSummaryRole ("not in this build yet · not run"). Unavailable stages show muted titles.
#pragma once

#include <QStyledItemDelegate>

namespace swan::ui {

class StageItemDelegate : public QStyledItemDelegate {
  Q_OBJECT

 public:
  using QStyledItemDelegate::QStyledItemDelegate;

  void paint(QPainter* painter, const QStyleOptionViewItem& option,
             const QModelIndex& index) const override;
  [[nodiscard]] QSize sizeHint(const QStyleOptionViewItem& option,
                               const QModelIndex& index) const override;
};

}  // namespace swan::ui
