// The `report` stage's adapter for the pipeline (core/pipeline/stage.h).
#pragma once

#include "core/pipeline/stage.h"

namespace swan::report {

pipeline::StageDefinition ReportStageDefinition();

}  // namespace swan::report
