// The `track` stage's adapter for the pipeline (core/pipeline/stage.h).
#pragma once

#include "core/pipeline/stage.h"

namespace swan::track {

pipeline::StageDefinition TrackStageDefinition();

}  // namespace swan::track
