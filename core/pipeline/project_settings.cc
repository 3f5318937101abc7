#include "core/pipeline/project_settings.h"

#include "core/common/rng.h"

namespace swan::pipeline {

const ParamTable<ProjectSettings>& ProjectSettingsTable() {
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
