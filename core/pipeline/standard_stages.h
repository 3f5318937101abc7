// The product's pipeline: the nine stages of DESIGN.md §1 in order, with their inputs.
//
// A stage whose implementation has not landed yet is registered without a backend: it shows in
// `swan params`, the GUI and the run summary as unavailable, and a run stops before it. It never
// pretends to produce output.
#pragma once

#include "core/pipeline/stage.h"

namespace swan::pipeline {

StageRegistry StandardStages();

}  // namespace swan::pipeline
