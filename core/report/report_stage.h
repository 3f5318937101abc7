// The `report` stage's adapter for the pipeline (core/pipeline/stage.h): gathers every upstream
// artifact it can read (missing or unreadable ones become notes, never failures), runs
// BuildReport (report.h) and writes report.html and metrics.json.
#pragma once

#include "core/pipeline/stage.h"
#include "core/report/report.h"

namespace swan::report {

pipeline::StageDefinition ReportStageDefinition();

// What the report stage reads from its inputs: the structured prompt, the video's first frame
// (scaled to 480 px wide), track_metrics.json of the track artifact, the safe show and its
// certificate, the flight log, and compute_seconds from each input's manifest.json.
ReportInputs GatherReportInputs(const pipeline::StageContext& ctx);

}  // namespace swan::report
