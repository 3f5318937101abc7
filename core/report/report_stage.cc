#include "core/report/report_stage.h"

namespace swan::report {

pipeline::StageDefinition ReportStageDefinition() {
  pipeline::StageDefinition stage;
  stage.name = "report";
  stage.title = "Report";
  stage.doc = "Writes report.html and metrics.json";
  stage.inputs = {"prompt", "video", "segment", "track", "plan", "safety", "simulate"};
  return stage;
}

}  // namespace swan::report
