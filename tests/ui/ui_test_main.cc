// Runs every QtTest suite of swan_ui_tests; fails when any test failed.
#include <QApplication>
#include <QStandardPaths>

#include "tests/ui/ui_tests.h"

int main(int argc, char** argv) {
  QApplication app(argc, argv);
  QApplication::setApplicationName(QStringLiteral("swan_ui_tests"));
  // Settings the window saves on close go to a test location, not the user's.
  QStandardPaths::setTestModeEnabled(true);
  namespace t = swan::ui::testing;
  int failures = 0;
  failures += t::RunQtAdapterTests(argc, argv);
  failures += t::RunProjectSessionTests(argc, argv);
  failures += t::RunStageListModelTests(argc, argv);
  failures += t::RunParamFormTests(argc, argv);
  failures += t::RunMainWindowTests(argc, argv);
  failures += t::RunPipelineRunnerTests(argc, argv);
  failures += t::RunShowTimelineTests(argc, argv);
  failures += t::RunWorkflowTests(argc, argv);
  return failures == 0 ? 0 : 1;
}
