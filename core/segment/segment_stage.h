// The `segment` stage's adapter for the pipeline (core/pipeline/stage.h): Video (+ the prompt's
// segmentation_prompt) -> MaskSequence (masks.json + masks/*.png, SaveMaskSequence's layout).
//
// Backends: "classical" (default, classical.h), "isnet" (isnet.h; needs the ISNet weights) and
// "truth" (copies the studio ground-truth masks that a studio video artifact carries in
// <video dir>/ground_truth/; an error for any other video).
#pragma once

#include "core/common/params.h"
#include "core/pipeline/stage.h"
#include "core/segment/classical.h"
#include "core/segment/isnet.h"

namespace swan::segment {

struct SegmentParams {
  ClassicalParams classical;  // unprefixed
  IsnetParams isnet;          // isnet_*

  [[nodiscard]] Expected<void> Validate() const { return classical.Validate(); }
};

const ParamTable<SegmentParams>& SegmentParamTable();

pipeline::StageDefinition SegmentStageDefinition();

}  // namespace swan::segment
