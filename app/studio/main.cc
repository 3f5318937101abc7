// swan-studio [PROJECT_DIR]: the desktop application. Opens PROJECT_DIR when given, else the last
// project, else the default project out/default (created with the embedded default prompt, as
// `swan run` does); an error dialog explains a failure, then the window stays open without a
// project. Window layout and view options are restored from the previous session.
#include <QApplication>
#include <QCommandLineParser>
#include <QSettings>
#include <QStringList>
#include <QTimer>

#include "app/wiring/registry.h"
#include "ui/main_window.h"
#include "ui/project_session.h"
#include "ui/startup.h"

int main(int argc, char** argv) {
  QApplication app(argc, argv);
  QApplication::setOrganizationName(QStringLiteral("SWAN"));
  QApplication::setApplicationName(QStringLiteral("SWAN Studio"));
  QApplication::setApplicationVersion(QStringLiteral(SWAN_VERSION));

  QCommandLineParser parser;
  parser.setApplicationDescription(QStringLiteral("Text prompt to safe drone light show."));
  parser.addHelpOption();
  parser.addVersionOption();
  parser.addPositionalArgument(
      QStringLiteral("PROJECT_DIR"),
      QStringLiteral("A project folder to open (created with defaults if it holds no "
                     "project.json). Default: the last project, else out/default."),
      QStringLiteral("[PROJECT_DIR]"));
  parser.process(app);

  swan::ui::ProjectSession session(swan::app::BuildRegistry());
  swan::ui::MainWindow window(&session);
  const QSettings settings;
  window.RestoreSettings(settings);
  window.show();
  const QString dir = swan::ui::StartupProjectDir(parser.positionalArguments(), settings);
  // Once the event loop runs, so that an error dialog opens over a window already on screen.
  QTimer::singleShot(0, &window, [&window, dir] { window.OpenOrCreateProject(dir); });
  return QApplication::exec();
}
