// The GUI's model of "the open project": the stage registry plus at most one Project, with Qt
// signals so views follow every change. Every edit goes through Project::Set, so the GUI accepts
// exactly what project.json and the CLI accept, with the same error messages.
//
// Unsaved edits are kept in a recovery file beside project.json (project.recovery.json, written
// atomically after each edit) and never written over project.json unasked: Save writes
// project.json and removes the recovery file, as do Close and Discard. Opening a project whose
// recovery file is there reports it (HasRecovery) so the window can offer to restore it.
#pragma once

#include <QJsonValue>
#include <QObject>
#include <QString>
#include <nlohmann/json.hpp>
#include <optional>
#include <string_view>

#include "core/common/error.h"
#include "core/common/params.h"
#include "core/pipeline/project.h"
#include "core/pipeline/stage.h"
#include "core/pipeline/pipeline.h"

namespace swan::ui {

// The name of the project settings group, which the stage list shows as its first entry.
inline constexpr std::string_view kProjectGroup = "project";
// The recovery file of unsaved edits, beside project.json.
inline constexpr std::string_view kRecoveryFileName = "project.recovery.json";
// Where `swan run` puts its project when given none (relative to the working directory), and so
// where swan-studio opens (or creates) one for a new user.
inline constexpr std::string_view kDefaultProjectDir = "out/default";

class ProjectSession : public QObject {
  Q_OBJECT

 public:
  explicit ProjectSession(pipeline::StageRegistry registry, QObject* parent = nullptr);
  ~ProjectSession() override;

  ProjectSession(const ProjectSession&) = delete;
  ProjectSession& operator=(const ProjectSession&) = delete;

  [[nodiscard]] const pipeline::StageRegistry& Registry() const { return registry_; }

  [[nodiscard]] bool HasProject() const { return project_.has_value(); }
  // nullptr when no project is open.
  [[nodiscard]] const pipeline::Project* CurrentProject() const;
  // Unsaved edits since the project was opened, created or last saved.
  [[nodiscard]] bool IsModified() const { return modified_; }
  // The project folder, empty when none is open.
  [[nodiscard]] QString ProjectDir() const;
  // The folder's name ("whale-show"), empty when none is open.
  [[nodiscard]] QString ProjectName() const;

  // The schema of `group`: "project" or a stage name; nullptr if unknown.
  [[nodiscard]] const ParamSchema* SchemaFor(std::string_view group) const;
  // The current values of `group` (complete, validated); an empty object without a project.
  [[nodiscard]] nlohmann::json ValuesFor(std::string_view group) const;
  // The chosen backend of `stage`; empty when it has none or no project is open.
  [[nodiscard]] QString BackendOf(std::string_view stage) const;

  // Opens dir/project.json. On failure the previously open project stays open.
  Expected<void> Open(const QString& dir);
  // Creates a new project with default settings in `dir` (which must not hold a project.json)
  // and opens it.
  Expected<void> Create(const QString& dir);
  // Opens the project in `dir`, creating it with default settings (the embedded default prompt)
  // when the folder holds no project.json, as `swan run` does.
  Expected<void> OpenOrCreate(const QString& dir);
  // Writes project.json atomically and removes the recovery file.
  Expected<void> Save();
  // Closes the project; unsaved edits are dropped with their recovery file.
  void Close();
  // Drops unsaved edits: reopens project.json and removes the recovery file.
  Expected<void> Discard();

  // Whether the project just opened has a recovery file of edits that were never saved.
  [[nodiscard]] bool HasRecovery() const;
  // Applies the recovery file's settings (validated like project.json); the project is then
  // modified. kNotFound without one; errors of a corrupt one name the file.
  Expected<void> RestoreRecovery();
  // Deletes the recovery file without applying it.
  void DropRecovery();

  // Films the named studio clip (`swan studio list`): the studio backend with the clip's
  // subject, motion and set, and the clip's prompt, as `swan run --clip` sets them.
  Expected<void> UseStudioClip(const QString& clip);
  // Imports a video file as the reference video (video.backend = import, its absolute path), as
  // `swan run --video FILE` does. kNotFound naming the file when it does not exist.
  Expected<void> UseVideoFile(const QString& file);
  // Saves into the project (in memory; the project is then modified) the parameters a run
  // changed upstream (RunSummary::adjustments), so the settings say what was run.
  Expected<void> ApplyAdjustments(const std::vector<pipeline::UpstreamRetry>& adjustments);

  // Sets one value by dotted name ("project.seed", "track.repel_weight", "track.backend"). On
  // failure nothing changes and the error names the field, the value and the allowed range.
  // A value equal to the current one succeeds without marking the project modified.
  Expected<void> Set(const QString& dotted_name, const nlohmann::json& value);
  // The same for a value edited in a form: converted by the parameter's schema type first.
  Expected<void> SetFromQt(const QString& dotted_name, const QJsonValue& value);

 Q_SIGNALS:
  // A project was opened, created or closed: every view reloads.
  void projectReplaced();
  // One value (or a backend choice) changed.
  void valueChanged(const QString& dotted_name);
  void modifiedChanged(bool modified);
  void saved();

 private:
  void SetModified(bool modified);
  void WriteRecovery();
  [[nodiscard]] std::filesystem::path RecoveryPath() const;

  pipeline::StageRegistry registry_;
  std::optional<pipeline::Project> project_;
  bool modified_ = false;
};

}  // namespace swan::ui
