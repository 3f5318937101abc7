// The `plan` stage's adapter for the pipeline (core/pipeline/stage.h).
#pragma once

#include "core/pipeline/stage.h"

namespace swan::plan {

pipeline::StageDefinition PlanStageDefinition();

}  // namespace swan::plan
