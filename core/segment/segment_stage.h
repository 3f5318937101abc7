// The `segment` stage's adapter for the pipeline (core/pipeline/stage.h).
#pragma once

#include "core/pipeline/stage.h"

namespace swan::segment {

pipeline::StageDefinition SegmentStageDefinition();

}  // namespace swan::segment
