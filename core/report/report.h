// The `report` stage's typed function: turns what the pipeline produced (the safe show, the
// simulated flight, the safety certificate, the tracker's metrics, the stage timings, preview
// stills) into metrics.json and a self-contained report.html.
//
// Everything but the show title is optional: a missing input becomes a note in both outputs and
// the sections that need it are left out, so a report can be written for a partial pipeline.
// report.html has no scripts and no external references: CSS is inline, charts are inline SVG
// generated here, stills are PNG data URIs. The numbers in the HTML are the numbers in
// metrics.json.
#pragma once

#include <nlohmann/json.hpp>
#include <optional>
#include <string>
#include <vector>

#include "core/common/diagnostic.h"
#include "core/common/error.h"
#include "core/common/params.h"
#include "core/common/progress.h"
#include "core/model/flight_log.h"
#include "core/model/safe_show.h"
#include "core/model/safety_certificate.h"
#include "core/report/flight_metrics.h"

namespace swan::report {

// One stage's run time as the pipeline recorded it (manifest.json's compute_seconds).
struct StageTiming {
  std::string stage;
  std::string backend;
  double seconds = 0.0;
};

// A preview image: PNG bytes and a caption.
struct Still {
  std::string caption;
  std::string png;
};

struct ReportInputs {
  std::string title = "SWAN show report";
  std::optional<nlohmann::json> prompt;  // the structured prompt (prompt_spec.h ToJson)
  std::optional<SafeShow> safe_show;
  std::optional<FlightLog> flight_log;
  std::optional<SafetyCertificate> certificate;
  std::optional<nlohmann::json> track_metrics;  // the track artifact's track_metrics.json
  std::vector<StageTiming> timings;             // in pipeline order
  std::vector<Still> stills;
  std::vector<std::string> notes;  // what the caller could not load, and why
};

struct ReportParams {
  // The physical footprint of the contact check (flight_metrics.h FootprintParams).
  double footprint_radius_m = 0.07;
  double footprint_height_m = 0.03;
  // The shifts searched by the lag estimator.
  double min_lag_s = -0.5;
  double max_lag_s = 1.5;
  double lag_step_s = 0.02;
  int figure3_points = 400;
  // Formation snapshots drawn as SVG from the flown positions (0: none).
  int formation_snapshots = 3;
  // Used for Figure 3's normalisation when neither the certificate nor a known vehicle preset
  // gives the envelope.
  double fallback_envelope_xy_m = 0.225;
  double fallback_envelope_z_m = 0.45;

  // kInvalidParams when min_lag_s > max_lag_s.
  [[nodiscard]] Expected<void> Validate() const;
};

const ParamTable<ReportParams>& ReportParamTable();

struct ReportResult {
  nlohmann::json metrics;  // metrics.json
  std::string html;        // report.html
  std::optional<FlightMetrics> flight;
  // report.contact (error: simulated drones touched), report.missing (warning: an input was
  // absent), report.summary (info).
  Diagnostics diagnostics;
};

// kInvalidParams if `params` fails Validate(); kCancelled. Missing inputs are not errors.
Expected<ReportResult> BuildReport(const ReportInputs& inputs, const ReportParams& params,
                                   const Progress& progress = {});

// Standard base64 (RFC 4648) with padding.
std::string Base64(std::string_view bytes);
// Escapes &, <, >, " and ' for HTML text and attribute values.
std::string HtmlEscape(std::string_view text);

}  // namespace swan::report
