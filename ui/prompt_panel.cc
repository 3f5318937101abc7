#include "ui/prompt_panel.h"

#include <QComboBox>
#include <QFileDialog>
#include <QFormLayout>
#include <QHBoxLayout>
#include <QJsonValue>
#include <QKeySequence>
#include <QLabel>
#include <QPlainTextEdit>
#include <QPushButton>
#include <QSignalBlocker>
#include <QSpinBox>
#include <QVBoxLayout>
#include <limits>

#include "core/model/vehicle_preset.h"
#include "core/pipeline/project_settings.h"
#include "core/studio/studio_scene.h"
#include "ui/int64_spin_box.h"
#include "ui/project_session.h"
#include "ui/qt_adapter.h"

namespace swan::ui {
namespace {

// Items of the source box before the clip names.
constexpr int kFromPromptItem = 0;
constexpr int kVideoFileItem = 1;
constexpr int kFirstClipItem = 2;
constexpr int kPromptLines = 4;

// The studio fields a named clip sets (core/studio StudioClipParams), by which the panel tells
// which clip a project films.
constexpr const char* kClipKeys[] = {"subject", "mocap_file", "mocap_start_s", "background"};

}  // namespace

PromptPanel::PromptPanel(ProjectSession* session, QWidget* parent)
    : QWidget(parent), session_(session) {
  setObjectName(QStringLiteral("prompt_panel"));

  prompt_ = new QPlainTextEdit(this);
  prompt_->setObjectName(QStringLiteral("prompt_edit"));
  prompt_->setTabChangesFocus(true);
  prompt_->setPlaceholderText(tr("Describe the show: a subject and what it does"));
  prompt_->setFixedHeight(prompt_->fontMetrics().lineSpacing() * kPromptLines + 12);
  connect(prompt_, &QPlainTextEdit::textChanged, this, [this] {
    if (!filling_) Apply(QStringLiteral("project.prompt"), prompt_->toPlainText());
  });

  clip_ = new QComboBox(this);
  clip_->setObjectName(QStringLiteral("clip_box"));
  clip_->addItem(tr("Studio: subject from the prompt"));
  clip_->addItem(tr("Imported video file"));
  for (const std::string& name : studio::StudioClipNames()) {
    clip_->addItem(tr("Studio clip: %1").arg(ToQString(name)), ToQString(name));
  }
  connect(clip_, &QComboBox::currentIndexChanged, this, &PromptPanel::OnClipChosen);
  import_ = new QPushButton(tr("Import video..."), this);
  import_->setObjectName(QStringLiteral("import_video"));
  connect(import_, &QPushButton::clicked, this, &PromptPanel::ChooseVideoFile);
  source_label_ = new QLabel(this);
  source_label_->setObjectName(QStringLiteral("source_label"));
  source_label_->setWordWrap(true);
  QFont small = source_label_->font();
  small.setPointSizeF(small.pointSizeF() * 0.9);
  source_label_->setFont(small);

  const ParamSchema& project_schema = pipeline::ProjectSettingsTable().Schema();
  drones_ = new QSpinBox(this);
  drones_->setObjectName(QStringLiteral("drones_box"));
  if (const ParamInfo* info = project_schema.Find("drones")) {
    drones_->setRange(static_cast<int>(info->min.value_or(1)),
                      static_cast<int>(info->max.value_or(10000)));
  }
  drones_->setKeyboardTracking(false);
  connect(drones_, &QSpinBox::valueChanged, this, [this](int value) {
    if (!filling_) Apply(QStringLiteral("project.drones"), QJsonValue(qint64{value}));
  });

  preset_ = new QComboBox(this);
  preset_->setObjectName(QStringLiteral("preset_box"));
  for (const std::string& name : VehiclePresetNames()) preset_->addItem(ToQString(name));
  connect(preset_, &QComboBox::currentTextChanged, this, [this](const QString& name) {
    if (!filling_) Apply(QStringLiteral("plan.vehicle_preset"), name);
  });

  seed_ = new Int64SpinBox(this);
  seed_->setObjectName(QStringLiteral("seed_box"));
  if (const ParamInfo* info = project_schema.Find("seed")) {
    seed_->SetRange(static_cast<qint64>(info->min.value_or(0)),
                    static_cast<qint64>(info->max.value_or(std::numeric_limits<int>::max())));
  }
  connect(seed_, &Int64SpinBox::valueChanged, this, [this](qint64 value) {
    if (!filling_) Apply(QStringLiteral("project.seed"), QJsonValue(value));
  });

  preview_ = new QPushButton(tr("Preview"), this);
  preview_->setObjectName(QStringLiteral("preview_button"));
  preview_->setToolTip(tr("Prompt \u2192 plan: the unconstrained formation (Ctrl+Return)"));
  preview_->setDefault(true);
  QFont bold = preview_->font();
  bold.setBold(true);
  preview_->setFont(bold);
  safety_ = new QPushButton(tr("Run safety filter"), this);
  safety_->setObjectName(QStringLiteral("safety_button"));
  safety_->setToolTip(tr("Safety \u2192 simulate \u2192 report: the flyable, certified show"));
  export_ = new QPushButton(tr("Export..."), this);
  export_->setObjectName(QStringLiteral("export_button"));
  export_->setToolTip(tr("Write the Crazyflie, Crazyswarm2, Skybrush and CSV show files"));
  cancel_ = new QPushButton(tr("Cancel"), this);
  cancel_->setObjectName(QStringLiteral("cancel_button"));
  cancel_->setToolTip(tr("Stop the running stage (Esc); earlier results stay"));
  connect(preview_, &QPushButton::clicked, this, &PromptPanel::previewRequested);
  connect(safety_, &QPushButton::clicked, this, &PromptPanel::safetyRequested);
  connect(export_, &QPushButton::clicked, this, &PromptPanel::exportRequested);
  connect(cancel_, &QPushButton::clicked, this, &PromptPanel::cancelRequested);

  error_ = new QLabel(this);
  error_->setObjectName(QStringLiteral("prompt_panel_error"));
  error_->setWordWrap(true);
  error_->setStyleSheet(QStringLiteral("color: #d04040;"));
  error_->hide();

  auto* source_row = new QHBoxLayout;
  source_row->addWidget(clip_, 1);
  source_row->addWidget(import_);
  auto* form = new QFormLayout;
  form->setFieldGrowthPolicy(QFormLayout::AllNonFixedFieldsGrow);
  form->addRow(tr("Prompt"), prompt_);
  form->addRow(tr("Video"), source_row);
  form->addRow(QString(), source_label_);
  form->addRow(tr("Drones"), drones_);
  form->addRow(tr("Vehicle"), preset_);
  form->addRow(tr("Seed"), seed_);
  auto* buttons = new QHBoxLayout;
  buttons->addWidget(preview_, 2);
  buttons->addWidget(safety_, 2);
  buttons->addWidget(export_, 1);
  buttons->addWidget(cancel_, 1);
  auto* layout = new QVBoxLayout(this);
  layout->setContentsMargins(6, 6, 6, 6);
  layout->addLayout(form);
  layout->addLayout(buttons);
  layout->addWidget(error_);

  connect(session_, &ProjectSession::projectReplaced, this, &PromptPanel::Reload);
  connect(session_, &ProjectSession::valueChanged, this, &PromptPanel::Reload);
  Reload();
  SetRunning(false);
}

QString PromptPanel::ErrorText() const { return error_->isVisible() ? error_->text() : QString(); }

void PromptPanel::SetRunning(bool running) {
  const bool has_project = session_->HasProject();
  for (QPushButton* button : {preview_, safety_, export_}) {
    button->setEnabled(has_project && !running);
  }
  cancel_->setEnabled(running);
}

void PromptPanel::Apply(const QString& dotted_name, const QJsonValue& value) {
  const auto applied = session_->SetFromQt(dotted_name, value);
  ShowResult(applied ? QString() : swan::ui::ErrorText(applied.error()));
}

void PromptPanel::ShowResult(const QString& message) {
  error_->setText(message);
  error_->setVisible(!message.isEmpty());
}

void PromptPanel::OnClipChosen(int index) {
  if (filling_) return;
  if (index == kVideoFileItem) {
    ChooseVideoFile();
    return;
  }
  Expected<void> applied;
  if (index == kFromPromptItem) {
    applied = session_->Set(QStringLiteral("video.backend"), "studio");
    if (applied) applied = session_->Set(QStringLiteral("video.studio_from_prompt"), true);
  } else {
    applied = session_->UseStudioClip(clip_->itemData(index).toString());
  }
  ShowResult(applied ? QString() : swan::ui::ErrorText(applied.error()));
  Reload();
}

void PromptPanel::ChooseVideoFile() {
  const QString file = QFileDialog::getOpenFileName(
      this, tr("Import a reference video"), session_->ProjectDir(),
      tr("Videos (*.mp4 *.mov *.mkv *.avi *.webm);;All files (*)"));
  if (file.isEmpty()) {
    Reload();
    return;
  }
  ImportVideo(file);
}

void PromptPanel::ImportVideo(const QString& file) {
  const auto applied = session_->UseVideoFile(file);
  ShowResult(applied ? QString() : swan::ui::ErrorText(applied.error()));
  Reload();
}

void PromptPanel::Reload() {
  filling_ = true;
  const bool has_project = session_->HasProject();
  setEnabled(has_project);
  const nlohmann::json project = session_->ValuesFor(kProjectGroup);
  const nlohmann::json video = session_->ValuesFor("video");
  const nlohmann::json plan = session_->ValuesFor("plan");
  if (project.contains("prompt")) {
    const QString prompt = ToQString(project["prompt"].get<std::string>());
    if (prompt_->toPlainText() != prompt) {
      const QSignalBlocker block(prompt_);
      prompt_->setPlainText(prompt);
    }
    drones_->setValue(project["drones"].get<int>());
    seed_->SetValue(project["seed"].get<qint64>());
  }
  if (plan.contains("vehicle_preset")) {
    preset_->setCurrentText(ToQString(plan["vehicle_preset"].get<std::string>()));
  }
  const QString backend = session_->BackendOf("video");
  int item = kFromPromptItem;
  QString source;
  if (backend == QStringLiteral("import")) {
    item = kVideoFileItem;
    source = tr("Video file: %1")
                 .arg(ToQString(video.value("import_path", std::string())));
  } else if (backend == QStringLiteral("studio") && video.value("studio_from_prompt", true)) {
    source = tr("The offline studio films the subject the prompt names.");
  } else if (backend == QStringLiteral("studio")) {
    source = tr("The studio films these settings (not taken from the prompt).");
    for (int i = kFirstClipItem; i < clip_->count(); ++i) {
      auto params = studio::StudioClipParams(ToStdString(clip_->itemData(i).toString()));
      if (!params) continue;
      const nlohmann::json clip = studio::StudioParamTable().ToJson(*params);
      bool same = true;
      for (const char* key : kClipKeys) same = same && video.value(key, nlohmann::json()) == clip[key];
      if (same) {
        item = i;
        source = tr("The studio films the clip %1.").arg(clip_->itemData(i).toString());
        break;
      }
    }
  } else if (!backend.isEmpty()) {
    source = tr("Video backend: %1").arg(backend);
  }
  clip_->setCurrentIndex(item);
  source_label_->setText(source);
  filling_ = false;
}

}  // namespace swan::ui
