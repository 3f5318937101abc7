// The product's stage registry with every backend this build has, wired in by the application
// layer (backends that need GL or Qt live above core and are attached here).
#pragma once

#include "core/pipeline/stage.h"

namespace swan::app {

pipeline::StageRegistry BuildRegistry();

}  // namespace swan::app
