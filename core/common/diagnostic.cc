#include "core/common/diagnostic.h"

#include <nlohmann/json.hpp>
#include <sstream>

namespace swan {

std::string_view SeverityName(Severity severity) {
  switch (severity) {
    case Severity::kInfo:
      return "info";
    case Severity::kWarning:
      return "warning";
    case Severity::kError:
      return "error";
  }
  return "error";
}

std::string Diagnostic::ToString() const {
  std::ostringstream out;
  out << SeverityName(severity) << ' ' << code;
  if (drone || time_s) {
    out << " [";
    if (drone) out << "drone " << *drone;
    if (drone && time_s) out << ", ";
    if (time_s) out << "t=" << *time_s << " s";
    out << ']';
  }
  out << ": " << message;
  return out.str();
}

void to_json(nlohmann::json& j, const Diagnostic& d) {
  j = nlohmann::json{
      {"severity", SeverityName(d.severity)}, {"code", d.code}, {"message", d.message}};
  if (d.drone) j["drone"] = *d.drone;
  if (d.time_s) j["time_s"] = *d.time_s;
}

void from_json(const nlohmann::json& j, Diagnostic& d) {
  const std::string severity = j.at("severity").get<std::string>();
  d.severity = severity == "error"     ? Severity::kError
               : severity == "warning" ? Severity::kWarning
                                       : Severity::kInfo;
  d.code = j.at("code").get<std::string>();
  d.message = j.at("message").get<std::string>();
  d.drone = j.contains("drone") ? std::optional<int>(j["drone"].get<int>()) : std::nullopt;
  d.time_s = j.contains("time_s") ? std::optional<double>(j["time_s"].get<double>()) : std::nullopt;
}

}  // namespace swan
