#include "core/pipeline/project_settings.h"

namespace swan::pipeline {

const ParamTable<ProjectSettings>& ProjectSettingsTable() {
  // 2^53: the largest seed a JSON reader in any language keeps exactly.
  constexpr std::int64_t kMaxSeed = std::int64_t{1} << 53;
  static const auto table =
      ParamTable<ProjectSettings>("project")
          .String("prompt", &ProjectSettings::prompt,
                  "What the show depicts, in plain words (the paper's user prompt)")
          .Int("seed", &ProjectSettings::seed, "", std::int64_t{0}, kMaxSeed,
               "Seed of every random choice; the same seed gives bit-identical artifacts")
          .Int("drones", &ProjectSettings::drones, "drones", 1, 10000,
               "Number of drones the show is designed for (N in the paper)");
  return table;
}

}  // namespace swan::pipeline
