// The `simulate` stage's adapter for the pipeline (core/pipeline/stage.h).
#pragma once

#include "core/pipeline/stage.h"

namespace swan::simulate {

pipeline::StageDefinition SimulateStageDefinition();

}  // namespace swan::simulate
