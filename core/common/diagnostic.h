// Non-fatal findings of a stage: warnings a user should see, attached to a drone and a time
// where they have one (e.g. "drone 17 comes within 0.12 m of drone 40 at t = 31.2 s").
#pragma once

#include <nlohmann/json_fwd.hpp>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

namespace swan {

enum class Severity { kInfo, kWarning, kError };

std::string_view SeverityName(Severity severity);

struct Diagnostic {
  Severity severity = Severity::kInfo;
  std::string code;              // Stable dotted identifier, e.g. "track.low-coverage".
  std::optional<int> drone;      // Drone (or track slot) index, when the finding concerns one.
  std::optional<double> time_s;  // Show or video time in seconds, when it has one.
  std::string message;           // One sentence for the user.

  // "warning track.low-coverage [drone 3, t=1.25 s]: ..."
  [[nodiscard]] std::string ToString() const;
};

using Diagnostics = std::vector<Diagnostic>;

void to_json(nlohmann::json& j, const Diagnostic& d);
void from_json(const nlohmann::json& j, Diagnostic& d);

}  // namespace swan
