#include "ui/stage_page.h"

#include <QComboBox>
#include <QFormLayout>
#include <QGroupBox>
#include <QLabel>
#include <QStringList>
#include <QVBoxLayout>

#include "ui/param_form.h"
#include "ui/project_session.h"
#include "ui/qt_adapter.h"

namespace swan::ui {
namespace {

constexpr double kTitleScale = 1.5;

QLabel* MakeTitle(const QString& text, QWidget* parent) {
  auto* title = new QLabel(text, parent);
  title->setObjectName(QStringLiteral("stage_title"));
  QFont font = title->font();
  font.setPointSizeF(font.pointSizeF() * kTitleScale);
  font.setBold(true);
  title->setFont(font);
  return title;
}

QLabel* MakeWrapped(const QString& text, const QString& object_name, QWidget* parent) {
  auto* label = new QLabel(text, parent);
  label->setObjectName(object_name);
  label->setWordWrap(true);
  label->setTextInteractionFlags(Qt::TextSelectableByMouse);
  return label;
}

}  // namespace

StagePage::StagePage(const ProjectSession* session, const QString& group,
                     const QString& cache_status, QWidget* parent)
    : QWidget(parent), group_(group) {
  auto* layout = new QVBoxLayout(this);
  const std::string group_name = ToStdString(group);
  const ParamSchema* schema = session->SchemaFor(group_name);
  Q_ASSERT(schema);

  if (group_name == kProjectGroup) {
    layout->addWidget(MakeTitle(tr("Project"), this));
    layout->addWidget(MakeWrapped(
        tr("What the show depicts, its seed and the size of the fleet. Every stage reads these; "
           "changing one invalidates the cached results of the stages that use it."),
        QStringLiteral("stage_doc"), this));
  } else {
    const pipeline::StageDefinition* stage = session->Registry().Find(group_name);
    Q_ASSERT(stage);
    layout->addWidget(MakeTitle(ToQString(stage->title), this));
    layout->addWidget(MakeWrapped(ToQString(stage->doc), QStringLiteral("stage_doc"), this));

    auto* details = new QFormLayout;
    details->setFieldGrowthPolicy(QFormLayout::AllNonFixedFieldsGrow);
    QStringList inputs;
    for (const std::string& input : stage->inputs) {
      const pipeline::StageDefinition* upstream = session->Registry().Find(input);
      inputs << (upstream ? ToQString(upstream->title) : ToQString(input));
    }
    details->addRow(tr("Stage"),
                    MakeWrapped(ToQString(stage->name), QStringLiteral("stage_name"), this));
    details->addRow(tr("Inputs"), MakeWrapped(inputs.isEmpty() ? tr("the project settings")
                                                               : inputs.join(QStringLiteral(", ")),
                                              QStringLiteral("stage_inputs"), this));
    details->addRow(tr("Cache"),
                    MakeWrapped(cache_status.isEmpty() ? tr("no project open") : cache_status,
                                QStringLiteral("cache_status"), this));

    auto* backend_field = new QWidget(this);
    auto* backend_layout = new QVBoxLayout(backend_field);
    backend_layout->setContentsMargins(0, 0, 0, 0);
    backend_box_ = new QComboBox(backend_field);
    backend_box_->setObjectName(QStringLiteral("backend_combo"));
    for (const auto& backend : stage->backends) {
      backend_box_->addItem(ToQString(backend.name));
      backend_box_->setItemData(backend_box_->count() - 1, ToQString(backend.doc), Qt::ToolTipRole);
    }
    backend_layout->addWidget(backend_box_);
    if (stage->IsAvailable()) {
      const QString chosen = session->BackendOf(group_name);
      backend_box_->setCurrentIndex(std::max(
          0,
          backend_box_->findText(chosen.isEmpty() ? ToQString(stage->default_backend) : chosen)));
      backend_box_->setEnabled(session->HasProject());
      connect(backend_box_, &QComboBox::currentIndexChanged, this, [this](int index) {
        if (index < 0) return;
        Q_EMIT valueEdited(group_ + QStringLiteral(".backend"),
                           QJsonValue(backend_box_->itemText(index)));
      });
    } else {
      backend_box_->addItem(tr("none"));
      backend_box_->setEnabled(false);
      auto* note = MakeWrapped(
          tr("This build has no backend for this stage yet, so a pipeline run stops before it. "
             "Its parameters appear here when it lands."),
          QStringLiteral("backend_note"), backend_field);
      note->setForegroundRole(QPalette::PlaceholderText);
      backend_layout->addWidget(note);
    }
    backend_error_ = MakeWrapped(QString(), QStringLiteral("backend_error"), backend_field);
    backend_error_->setStyleSheet(QStringLiteral("color: #c62828;"));
    backend_error_->hide();
    backend_layout->addWidget(backend_error_);
    details->addRow(tr("Backend"), backend_field);
    layout->addLayout(details);
  }

  auto* box = new QGroupBox(tr("Parameters"), this);
  auto* box_layout = new QVBoxLayout(box);
  form_ = new ParamForm(*schema, session->ValuesFor(group_name), box);
  form_->setEnabled(session->HasProject());
  box_layout->addWidget(form_);
  layout->addWidget(box);
  layout->addStretch(1);

  connect(form_, &ParamForm::valueEdited, this, [this](const QString& name, const QJsonValue& v) {
    Q_EMIT valueEdited(group_ + QLatin1Char('.') + name, v);
  });
}

void StagePage::SetBackendError(const QString& message) {
  if (!backend_error_) return;
  backend_error_->setText(message);
  backend_error_->setVisible(!message.isEmpty());
}

}  // namespace swan::ui
