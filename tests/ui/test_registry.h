// A two-stage registry whose stages have backends and parameters, for tests that need what the
// product's stages do not have yet.
#pragma once

#include <fstream>
#include <string>

#include "core/common/params.h"
#include "core/pipeline/stage.h"

namespace swan::ui::testing {

struct AlphaParams {
  double gain = 0.5;
  int passes = 3;
};

inline const ParamTable<AlphaParams>& AlphaParamTable() {
  static const auto table = ParamTable<AlphaParams>("alpha")
                                .Double("gain", &AlphaParams::gain, "", 0.0, 2.0, "Output gain")
                                .Int("passes", &AlphaParams::passes, "passes", 1, 9,
                                     "How often the stage runs over its input");
  return table;
}

// "alpha" (backends "fast" and "exact", parameters gain and passes) writes out.txt; "beta" reads
// alpha and has no backend.
inline pipeline::StageRegistry TestRegistry() {
  pipeline::StageRegistry registry;
  pipeline::StageDefinition alpha;
  alpha.name = "alpha";
  alpha.title = "Alpha stage";
  alpha.doc = "Writes one small file";
  alpha.params = AlphaParamTable().Schema();
  auto write = [](const pipeline::StageContext& context) -> Expected<pipeline::StageOutcome> {
    std::ofstream(context.output_dir / "out.txt") << context.params.dump();
    return pipeline::StageOutcome{};
  };
  alpha.backends = {pipeline::StageBackend{"fast", "The quick one", 1, write, {}},
                    pipeline::StageBackend{"exact", "The careful one", 1, write, {}}};
  alpha.default_backend = "fast";
  [[maybe_unused]] auto added = registry.Add(std::move(alpha));
  pipeline::StageDefinition beta;
  beta.name = "beta";
  beta.title = "Beta stage";
  beta.doc = "Not built yet";
  beta.inputs = {"alpha"};
  added = registry.Add(std::move(beta));
  return registry;
}

}  // namespace swan::ui::testing
