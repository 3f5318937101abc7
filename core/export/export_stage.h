// The `export` stage's adapter for the pipeline (core/pipeline/stage.h).
#pragma once

#include "core/pipeline/stage.h"

namespace swan::export_ {

pipeline::StageDefinition ExportStageDefinition();

}  // namespace swan::export_
