#include "app/wiring/registry.h"

#include <cassert>

#include "app/wiring/studio_backend.h"
#include "core/pipeline/standard_stages.h"

namespace swan::app {

pipeline::StageRegistry BuildRegistry() {
  pipeline::StageRegistry registry = pipeline::StandardStages();
  [[maybe_unused]] const auto added =
      registry.AddBackend("video", StudioVideoBackend(), /*make_default=*/true);
  assert(added && "the video stage is registered");
  return registry;
}

}  // namespace swan::app
