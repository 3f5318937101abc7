#include "core/safety/safety_stage.h"

namespace swan::safety {

pipeline::StageDefinition SafetyStageDefinition() {
  pipeline::StageDefinition stage;
  stage.name = "safety";
  stage.title = "Safety filter";
  stage.doc =
      "Distributed MPC: collision-free, within speed and acceleration limits, with a certificate";
  stage.inputs = {"plan"};
  return stage;
}

}  // namespace swan::safety
