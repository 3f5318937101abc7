#include "ui/project_session.h"

#include <QDir>
#include <QFileInfo>
#include <filesystem>
#include <system_error>
#include <utility>

#include "core/common/atomic_file.h"
#include "core/pipeline/project_settings.h"
#include "core/studio/studio_scene.h"
#include "ui/qt_adapter.h"

namespace swan::ui {

ProjectSession::ProjectSession(pipeline::StageRegistry registry, QObject* parent)
    : QObject(parent), registry_(std::move(registry)) {}

ProjectSession::~ProjectSession() = default;

const pipeline::Project* ProjectSession::CurrentProject() const {
  return project_ ? &*project_ : nullptr;
}

QString ProjectSession::ProjectDir() const {
  return project_ ? QDir::cleanPath(PathToQString(project_->Dir())) : QString();
}

QString ProjectSession::ProjectName() const {
  if (!project_) return {};
  const QString dir = ProjectDir();
  const QString name = QFileInfo(dir).fileName();
  return name.isEmpty() ? dir : name;
}

const ParamSchema* ProjectSession::SchemaFor(std::string_view group) const {
  if (group == kProjectGroup) return &pipeline::ProjectSettingsTable().Schema();
  const pipeline::StageDefinition* stage = registry_.Find(group);
  return stage ? &stage->params : nullptr;
}

nlohmann::json ProjectSession::ValuesFor(std::string_view group) const {
  if (!project_) return nlohmann::json::object();
  if (group == kProjectGroup) return pipeline::ProjectSettingsTable().ToJson(project_->Settings());
  if (!registry_.Find(group)) return nlohmann::json::object();
  return project_->Stage(group).params;
}

QString ProjectSession::BackendOf(std::string_view stage) const {
  if (!project_ || !registry_.Find(stage)) return {};
  return ToQString(project_->Stage(stage).backend);
}

Expected<void> ProjectSession::Open(const QString& dir) {
  auto opened = pipeline::Project::Open(registry_, ToPath(dir));
  if (!opened) return tl::unexpected<Error>(opened.error());
  project_.emplace(std::move(*opened));
  SetModified(false);
  Q_EMIT projectReplaced();
  return {};
}

Expected<void> ProjectSession::Create(const QString& dir) {
  auto created = pipeline::Project::Create(registry_, ToPath(dir), pipeline::ProjectSettings{});
  if (!created) return tl::unexpected<Error>(created.error());
  project_.emplace(std::move(*created));
  SetModified(false);
  Q_EMIT projectReplaced();
  return {};
}

Expected<void> ProjectSession::OpenOrCreate(const QString& dir) {
  std::error_code ec;
  if (std::filesystem::exists(ToPath(dir) / pipeline::kProjectFileName, ec)) return Open(dir);
  return Create(dir);
}

Expected<void> ProjectSession::Save() {
  if (!project_)
    return MakeError(ErrorCode::kInvalidArgument, "no project is open; nothing to save");
  if (auto ok = project_->Save(); !ok) return ok;
  DropRecovery();
  SetModified(false);
  Q_EMIT saved();
  return {};
}

void ProjectSession::Close() {
  if (!project_) return;
  if (modified_) DropRecovery();
  project_.reset();
  SetModified(false);
  Q_EMIT projectReplaced();
}

Expected<void> ProjectSession::Discard() {
  if (!project_) return {};
  DropRecovery();
  return Open(ProjectDir());
}

std::filesystem::path ProjectSession::RecoveryPath() const {
  return project_ ? project_->Dir() / kRecoveryFileName : std::filesystem::path();
}

bool ProjectSession::HasRecovery() const {
  std::error_code ec;
  return project_ && std::filesystem::exists(RecoveryPath(), ec);
}

Expected<void> ProjectSession::RestoreRecovery() {
  if (!HasRecovery()) {
    return MakeError(ErrorCode::kNotFound, "this project has no recovery file of unsaved edits");
  }
  const std::filesystem::path path = RecoveryPath();
  auto text = ReadFileToString(path);
  if (!text) return tl::unexpected(text.error());
  const auto document = nlohmann::json::parse(*text, nullptr, /*allow_exceptions=*/false);
  if (document.is_discarded()) {
    return MakeError(ErrorCode::kCorruptData, "'" + path.string() + "' is not valid JSON");
  }
  auto restored = pipeline::Project::FromJson(registry_, project_->Dir(), document, path.string());
  if (!restored) return tl::unexpected(restored.error());
  project_.emplace(std::move(*restored));
  SetModified(true);
  Q_EMIT projectReplaced();
  return {};
}

void ProjectSession::DropRecovery() {
  if (!project_) return;
  std::error_code ec;
  std::filesystem::remove(RecoveryPath(), ec);
}

void ProjectSession::WriteRecovery() {
  if (!project_) return;
  const std::string text = project_->ToJson().dump(2) + "\n";
  // Best effort: a recovery file that cannot be written must not block editing.
  [[maybe_unused]] auto written = WriteFileAtomic(RecoveryPath(), std::string_view(text));
}

Expected<void> ProjectSession::UseStudioClip(const QString& clip) {
  const std::string name = ToStdString(clip);
  auto params = studio::StudioClipParams(name);
  if (!params) return tl::unexpected(params.error());
  auto prompt = studio::StudioClipPrompt(name);
  if (!prompt) return tl::unexpected(prompt.error());
  const nlohmann::json all = studio::StudioParamTable().ToJson(*params);
  if (auto ok = Set(QStringLiteral("video.backend"), "studio"); !ok) return ok;
  if (auto ok = Set(QStringLiteral("video.studio_from_prompt"), false); !ok) return ok;
  for (const char* key : {"subject", "mocap_file", "mocap_start_s", "background"}) {
    if (auto ok = Set(QStringLiteral("video.") + QLatin1String(key), all.at(key)); !ok) return ok;
  }
  return Set(QStringLiteral("project.prompt"), *prompt);
}

Expected<void> ProjectSession::UseVideoFile(const QString& file) {
  std::error_code ec;
  const std::filesystem::path absolute = std::filesystem::absolute(ToPath(file), ec);
  if (ec || !std::filesystem::is_regular_file(absolute, ec)) {
    return MakeError(ErrorCode::kNotFound,
                     "video file '" + ToStdString(file) + "': no such file");
  }
  if (auto ok = Set(QStringLiteral("video.backend"), "import"); !ok) return ok;
  return Set(QStringLiteral("video.import_path"), absolute.string());
}

Expected<void> ProjectSession::ApplyAdjustments(
    const std::vector<pipeline::UpstreamRetry>& adjustments) {
  for (const auto& adjustment : adjustments) {
    if (auto ok = Set(ToQString(adjustment.stage + "." + adjustment.param), adjustment.value);
        !ok) {
      return ok;
    }
  }
  return {};
}

Expected<void> ProjectSession::Set(const QString& dotted_name, const nlohmann::json& value) {
  if (!project_) {
    return MakeError(
        ErrorCode::kInvalidArgument,
        "no project is open; open or create one before setting " + ToStdString(dotted_name));
  }
  const nlohmann::json before = project_->ToJson();
  if (auto ok = project_->Set(ToStdString(dotted_name), value); !ok) return ok;
  if (project_->ToJson() == before) return {};
  SetModified(true);
  WriteRecovery();
  Q_EMIT valueChanged(dotted_name);
  return {};
}

Expected<void> ProjectSession::SetFromQt(const QString& dotted_name, const QJsonValue& value) {
  const std::string name = ToStdString(dotted_name);
  const auto dot = name.find('.');
  if (dot != std::string::npos) {
    const std::string_view whole = name;
    const std::string_view group = whole.substr(0, dot);
    const std::string_view field = whole.substr(dot + 1);
    if (field == "backend") {
      if (!value.isString()) {
        return MakeError(ErrorCode::kInvalidParams, name + " must be the name of a backend");
      }
      return Set(dotted_name, nlohmann::json(ToStdString(value.toString())));
    }
    if (const ParamSchema* schema = SchemaFor(group)) {
      if (const ParamInfo* info = schema->Find(field)) {
        auto converted = FromQJsonValue(value, *info, group);
        if (!converted) return tl::unexpected<Error>(converted.error());
        return Set(dotted_name, *converted);
      }
    }
  }
  // Unknown names: Project::Set reports them with the list of groups or a suggestion.
  return Set(dotted_name, nlohmann::json(nullptr));
}

void ProjectSession::SetModified(bool modified) {
  if (modified_ == modified) return;
  modified_ = modified;
  Q_EMIT modifiedChanged(modified_);
}

}  // namespace swan::ui
