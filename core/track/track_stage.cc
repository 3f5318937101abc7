#include "core/track/track_stage.h"

namespace swan::track {

pipeline::StageDefinition TrackStageDefinition() {
  pipeline::StageDefinition stage;
  stage.name = "track";
  stage.title = "Point tracking";
  stage.doc = "Adaptive point tracking (Algorithm 1): trajectory segments with colours";
  stage.inputs = {"video", "segment"};
  return stage;
}

}  // namespace swan::track
