// The QtTest suites of swan_ui_tests, run one after another by ui_test_main.cc, and helpers they
// share.
#pragma once

#include <QString>
#include <QTemporaryDir>
#include <QtTest>

#include "core/pipeline/project.h"
#include "core/pipeline/project_settings.h"
#include "core/pipeline/stage.h"
#include "ui/qt_adapter.h"

namespace swan::ui::testing {

// Each returns QTest::qExec's result (0 when every test of the suite passed).
int RunQtAdapterTests(int argc, char** argv);
int RunProjectSessionTests(int argc, char** argv);
int RunStageListModelTests(int argc, char** argv);
int RunParamFormTests(int argc, char** argv);
int RunMainWindowTests(int argc, char** argv);
int RunPipelineRunnerTests(int argc, char** argv);
int RunShowTimelineTests(int argc, char** argv);
int RunWorkflowTests(int argc, char** argv);

// The nine stages of DESIGN.md §1, in pipeline order.
inline const QStringList& StandardStageNames() {
  static const QStringList names = {
      QStringLiteral("prompt"),   QStringLiteral("video"),  QStringLiteral("segment"),
      QStringLiteral("track"),    QStringLiteral("plan"),   QStringLiteral("safety"),
      QStringLiteral("simulate"), QStringLiteral("report"), QStringLiteral("export")};
  return names;
}

inline pipeline::ProjectSettings SampleSettings() {
  pipeline::ProjectSettings settings;
  settings.prompt = "A red fox leaping over a fence at dusk, tail streaming behind it.";
  settings.seed = 1234;
  settings.drones = 42;
  return settings;
}

// Creates a project with SampleSettings() in `dir`; fails the calling test otherwise.
inline bool CreateSampleProject(const pipeline::StageRegistry& registry, const QString& dir) {
  auto created = pipeline::Project::Create(registry, ToPath(dir), SampleSettings());
  if (!created) qWarning("Project::Create failed: %s", created.error().message.c_str());
  return created.has_value();
}

}  // namespace swan::ui::testing
