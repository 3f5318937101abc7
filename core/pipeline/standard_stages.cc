#include "core/pipeline/standard_stages.h"

#include <cassert>

#include "core/export/export_stage.h"
#include "core/plan/plan_stage.h"
#include "core/prompt/prompt_stage.h"
#include "core/report/report_stage.h"
#include "core/safety/safety_stage.h"
#include "core/segment/segment_stage.h"
#include "core/simulate/simulate_stage.h"
#include "core/track/track_stage.h"
#include "core/video/video_stage.h"

namespace swan::pipeline {

StageRegistry StandardStages() {
  StageRegistry registry;
  auto add = [&registry](StageDefinition stage) {
    [[maybe_unused]] const auto added = registry.Add(std::move(stage));
    assert(added && "the standard stages are registered in a valid order");
  };
  add(PromptStageDefinition());
  add(video::VideoStageDefinition());
  add(segment::SegmentStageDefinition());
  add(track::TrackStageDefinition());
  add(plan::PlanStageDefinition());
  add(safety::SafetyStageDefinition());
  add(simulate::SimulateStageDefinition());
  add(report::ReportStageDefinition());
  add(export_::ExportStageDefinition());
  return registry;
}

}  // namespace swan::pipeline
