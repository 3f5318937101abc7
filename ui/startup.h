// Which project swan-studio opens on start: the folder given on the command line, else the last
// project of the previous session (when its project.json is still there), else the default
// project `swan run` uses (out/default under the working directory, created with the embedded
// default prompt when missing), so a new user lands in a project with a Preview button.
#pragma once

#include <QSettings>
#include <QString>
#include <QStringList>

namespace swan::ui {

// The settings key of the last project folder (an absolute path).
inline constexpr const char* kLastProjectKey = "project/last";

// `arguments`: the positional command-line arguments.
[[nodiscard]] QString StartupProjectDir(const QStringList& arguments, const QSettings& settings);

}  // namespace swan::ui
