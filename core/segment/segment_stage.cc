#include "core/segment/segment_stage.h"

namespace swan::segment {

pipeline::StageDefinition SegmentStageDefinition() {
  pipeline::StageDefinition stage;
  stage.name = "segment";
  stage.title = "Segmentation";
  stage.doc = "Masks the primary subject in every frame";
  stage.inputs = {"prompt", "video"};
  return stage;
}

}  // namespace swan::segment
