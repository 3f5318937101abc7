#include "app/wiring/registry.h"

#include "core/pipeline/standard_stages.h"

namespace swan::app {

pipeline::StageRegistry BuildRegistry() {
  // No stage has a backend yet: prompt, video, segment, track, plan, safety, simulate, report and
  // export land in their own issues and attach their backends here.
  return pipeline::StandardStages();
}

}  // namespace swan::app
