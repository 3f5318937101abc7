#include "ui/startup.h"

#include <QDir>
#include <QFileInfo>

#include "core/pipeline/project.h"
#include "ui/project_session.h"
#include "ui/qt_adapter.h"

namespace swan::ui {

QString StartupProjectDir(const QStringList& arguments, const QSettings& settings) {
  if (!arguments.isEmpty()) return arguments.first();
  const QString last = settings.value(QLatin1String(kLastProjectKey)).toString();
  if (!last.isEmpty() &&
      QFileInfo::exists(QDir(last).filePath(ToQString(pipeline::kProjectFileName)))) {
    return last;
  }
  return ToQString(kDefaultProjectDir);
}

}  // namespace swan::ui
