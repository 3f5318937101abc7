#include "core/plan/plan_stage.h"

namespace swan::plan {

pipeline::StageDefinition PlanStageDefinition() {
  pipeline::StageDefinition stage;
  stage.name = "plan";
  stage.title = "Show planning";
  stage.doc =
      "Scales, allocates (min-cost flow) and assembles C2 drone trajectories with takeoff and "
      "landing";
  stage.inputs = {"track"};
  return stage;
}

}  // namespace swan::plan
