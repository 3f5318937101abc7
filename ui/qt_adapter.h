// The one place where core types (std::string, std::filesystem::path, nlohmann::json, swan::Error)
// meet Qt types. Widgets and view-models convert through these functions only.
#pragma once

#include <QJsonValue>
#include <QString>
#include <filesystem>
#include <nlohmann/json.hpp>
#include <string>
#include <string_view>

#include "core/common/error.h"
#include "core/common/params.h"

namespace swan::ui {

// UTF-8 both ways.
QString ToQString(std::string_view text);
std::string ToStdString(const QString& text);

// Paths in the local 8-bit encoding, as the file system sees them.
std::filesystem::path ToPath(const QString& path);
QString PathToQString(const std::filesystem::path& path);

// The message a user reads; the code is left out (it selects the CLI's exit status only).
QString ErrorText(const Error& error);

// JSON values into Qt: integers stay 64-bit integers (a seed up to 2^53 is kept exactly), objects
// and arrays become QJsonObject / QJsonArray.
QJsonValue ToQJsonValue(const nlohmann::json& value);

// A Qt value edited in a form, as the JSON the parameter `info` of `group` expects: an integral
// double becomes an integer for kInt, any number a double for kDouble. A value of the wrong kind
// (text for a number, a fractional number for an integer) fails with kInvalidParams naming
// "<group>.<name>", so the project's own validation sees only well-typed values and reports
// ranges itself.
Expected<nlohmann::json> FromQJsonValue(const QJsonValue& value, const ParamInfo& info,
                                        std::string_view group);

}  // namespace swan::ui
