#include "core/simulate/simulate_stage.h"

namespace swan::simulate {

pipeline::StageDefinition SimulateStageDefinition() {
  pipeline::StageDefinition stage;
  stage.name = "simulate";
  stage.title = "Flight simulation";
  stage.doc = "Flies the safe show in a quadrotor simulator";
  stage.inputs = {"safety"};
  return stage;
}

}  // namespace swan::simulate
