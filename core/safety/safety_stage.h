// The `safety` stage's adapter for the pipeline (core/pipeline/stage.h).
#pragma once

#include "core/pipeline/stage.h"

namespace swan::safety {

pipeline::StageDefinition SafetyStageDefinition();

}  // namespace swan::safety
