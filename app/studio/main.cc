// swan-studio [PROJECT_DIR]: the desktop application. Opens PROJECT_DIR when given (an error
// dialog explains a failure, then the window stays open without a project).
#include <QApplication>
#include <QCommandLineParser>
#include <QStringList>
#include <QTimer>

#include "app/wiring/registry.h"
#include "ui/main_window.h"
#include "ui/project_session.h"

int main(int argc, char** argv) {
  QApplication app(argc, argv);
  QApplication::setApplicationName(QStringLiteral("SWAN Studio"));
  QApplication::setApplicationVersion(QStringLiteral(SWAN_VERSION));

  QCommandLineParser parser;
  parser.setApplicationDescription(QStringLiteral("Text prompt to safe drone light show."));
  parser.addHelpOption();
  parser.addVersionOption();
  parser.addPositionalArgument(QStringLiteral("PROJECT_DIR"),
                               QStringLiteral("A project folder (holding project.json) to open."),
                               QStringLiteral("[PROJECT_DIR]"));
  parser.process(app);

  swan::ui::ProjectSession session(swan::app::BuildRegistry());
  swan::ui::MainWindow window(&session);
  window.show();
  if (const QStringList args = parser.positionalArguments(); !args.isEmpty()) {
    // Once the event loop runs, so that an error dialog opens over a window already on screen.
    QTimer::singleShot(0, &window, [&window, dir = args.first()] { window.OpenProject(dir); });
  }
  return QApplication::exec();
}
