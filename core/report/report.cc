#include "core/report/report.h"

#include <algorithm>
#include <cmath>
#include <limits>

#include "core/model/vehicle_preset.h"
#include "core/report/svg_chart.h"

namespace swan::report {
namespace {

constexpr char kFormat[] = "swan-report-metrics";
constexpr int kVersion = 1;
constexpr double kCmPerM = 100.0;

// JSON has no infinity: a value that was not measured is null.
nlohmann::json Number(double value) {
  return std::isfinite(value) ? nlohmann::json(value) : nlohmann::json(nullptr);
}

nlohmann::json ToJson(const MinimumDistance& d) {
  return {{"distance_cm", Number(d.distance_m * kCmPerM)},
          {"drone", d.drone},
          {"other_drone", d.other_drone},
          {"time_s", d.time_s}};
}

struct Envelope {
  double xy_m = 0.0;
  double z_m = 0.0;
  std::string source;
};

Envelope ResolveEnvelope(const ReportInputs& in, const ReportParams& params) {
  if (in.certificate) {
    return {in.certificate->limits.envelope_radius_xy_m, in.certificate->limits.envelope_radius_z_m,
            "safety certificate"};
  }
  if (in.safe_show) {
    if (auto preset = FindVehiclePreset(in.safe_show->show.vehicle_preset)) {
      return {preset->envelope_xy_m, preset->envelope_z_m, "vehicle preset " + preset->name};
    }
  }
  return {params.fallback_envelope_xy_m, params.fallback_envelope_z_m, "report fallback"};
}

// Flattens a JSON object into (dotted key, printable value) rows.
void Flatten(const nlohmann::json& j, const std::string& prefix,
             std::vector<std::pair<std::string, std::string>>& rows) {
  if (j.is_object()) {
    for (auto it = j.begin(); it != j.end(); ++it) {
      Flatten(it.value(), prefix.empty() ? it.key() : prefix + "." + it.key(), rows);
    }
  } else if (j.is_array()) {
    if (j.size() <= 8 &&
        std::all_of(j.begin(), j.end(), [](const auto& v) { return v.is_primitive(); })) {
      rows.emplace_back(prefix, j.dump());
    } else {
      rows.emplace_back(prefix, "[" + std::to_string(j.size()) + " values]");
    }
  } else if (j.is_number_float()) {
    rows.emplace_back(prefix, FormatNumber(j.get<double>(), 4));
  } else if (j.is_string()) {
    rows.emplace_back(prefix, j.get<std::string>());
  } else {
    rows.emplace_back(prefix, j.dump());
  }
}

std::string Table(const std::vector<std::string>& header,
                  const std::vector<std::vector<std::string>>& rows) {
  std::string s = "<table><thead><tr>";
  for (const auto& h : header) s += "<th>" + HtmlEscape(h) + "</th>";
  s += "</tr></thead><tbody>";
  for (const auto& row : rows) {
    s += "<tr>";
    for (const auto& cell : row) s += "<td>" + HtmlEscape(cell) + "</td>";
    s += "</tr>";
  }
  s += "</tbody></table>";
  return s;
}

std::string KeyValueTable(const std::vector<std::pair<std::string, std::string>>& rows) {
  std::vector<std::vector<std::string>> cells;
  for (const auto& [k, v] : rows) cells.push_back({k, v});
  return Table({"field", "value"}, cells);
}

std::string Cm(double metres) { return FormatNumber(metres * kCmPerM, 4); }

constexpr char kStyle[] =
    "body{font-family:sans-serif;margin:24px auto;max-width:1000px;color:#222;line-height:1.4}"
    "h1{font-size:24px;margin-bottom:4px}h2{font-size:18px;margin-top:28px;border-bottom:1px "
    "solid #ddd;padding-bottom:4px}table{border-collapse:collapse;margin:8px 0;font-size:13px}"
    "th,td{border:1px solid #ccc;padding:4px 8px;text-align:left}th{background:#f3f3f3}"
    ".note{background:#fff8e1;border-left:4px solid #f0b400;padding:6px 10px;margin:6px 0}"
    ".ok{color:#1a7f37;font-weight:bold}.bad{color:#c62828;font-weight:bold}"
    ".stills{display:flex;flex-wrap:wrap;gap:12px}.stills figure{margin:0}"
    "figcaption{font-size:12px;color:#555}img{max-width:480px;border:1px solid #ccc}"
    ".muted{color:#666;font-size:13px}";

}  // namespace

std::string Base64(std::string_view bytes) {
  static constexpr char kAlphabet[] =
      "ABCDEFGHIJKLMNOPQRSTUVWXYZabcdefghijklmnopqrstuvwxyz0123456789+/";
  std::string out;
  out.reserve((bytes.size() + 2) / 3 * 4);
  std::size_t i = 0;
  for (; i + 2 < bytes.size(); i += 3) {
    const auto n = (static_cast<std::uint32_t>(static_cast<unsigned char>(bytes[i])) << 16) |
                   (static_cast<std::uint32_t>(static_cast<unsigned char>(bytes[i + 1])) << 8) |
                   static_cast<std::uint32_t>(static_cast<unsigned char>(bytes[i + 2]));
    out += kAlphabet[(n >> 18) & 63];
    out += kAlphabet[(n >> 12) & 63];
    out += kAlphabet[(n >> 6) & 63];
    out += kAlphabet[n & 63];
  }
  const std::size_t rest = bytes.size() - i;
  if (rest > 0) {
    std::uint32_t n = static_cast<std::uint32_t>(static_cast<unsigned char>(bytes[i])) << 16;
    if (rest == 2) n |= static_cast<std::uint32_t>(static_cast<unsigned char>(bytes[i + 1])) << 8;
    out += kAlphabet[(n >> 18) & 63];
    out += kAlphabet[(n >> 12) & 63];
    out += rest == 2 ? kAlphabet[(n >> 6) & 63] : '=';
    out += '=';
  }
  return out;
}

std::string HtmlEscape(std::string_view text) {
  std::string out;
  out.reserve(text.size());
  for (char c : text) {
    switch (c) {
      case '&':
        out += "&amp;";
        break;
      case '<':
        out += "&lt;";
        break;
      case '>':
        out += "&gt;";
        break;
      case '"':
        out += "&quot;";
        break;
      case '\'':
        out += "&#39;";
        break;
      default:
        out += c;
    }
  }
  return out;
}

const ParamTable<ReportParams>& ReportParamTable() {
  static const auto table =
      ParamTable<ReportParams>("report")
          .Double("footprint_radius_m", &ReportParams::footprint_radius_m, "m", 0.001, 10.0,
                  "Contact check: radius of a drone's propeller-tip circle")
          .Double("footprint_height_m", &ReportParams::footprint_height_m, "m", 0.001, 10.0,
                  "Contact check: height of a drone's frame")
          .Double("min_lag_s", &ReportParams::min_lag_s, "s", -10.0, 10.0,
                  "Smallest shift the lag estimator tries")
          .Double("max_lag_s", &ReportParams::max_lag_s, "s", -10.0, 10.0,
                  "Largest shift the lag estimator tries")
          .Double("lag_step_s", &ReportParams::lag_step_s, "s", 0.001, 1.0,
                  "Grid step of the lag search before refinement")
          .Int("figure3_points", &ReportParams::figure3_points, "", 10, 100000,
               "Points of the Figure 3 curves")
          .Int("formation_snapshots", &ReportParams::formation_snapshots, "", 0, 12,
               "Formation stills drawn from the flown positions")
          .Double("fallback_envelope_xy_m", &ReportParams::fallback_envelope_xy_m, "m", 0.001,
                  100.0, "Figure 3 envelope (xy) when no certificate or preset gives one")
          .Double("fallback_envelope_z_m", &ReportParams::fallback_envelope_z_m, "m", 0.001, 100.0,
                  "Figure 3 envelope (z) when no certificate or preset gives one");
  return table;
}

Expected<void> ReportParams::Validate() const {
  if (min_lag_s > max_lag_s) {
    return MakeError(ErrorCode::kInvalidParams, "report.min_lag_s " + std::to_string(min_lag_s) +
                                                    " is above report.max_lag_s " +
                                                    std::to_string(max_lag_s) + "; swap them");
  }
  return {};
}

namespace {

struct Sections {
  std::string figure4d, figure3, figure6, contacts, tracker, certificate, simulation, stills,
      prompt;
};

std::vector<std::string> FormationSnapshots(const SafeShow& safe, const FlightLog& log, int count) {
  std::vector<std::string> svgs;
  if (count <= 0 || log.frame_count == 0) return svgs;
  const bool horizontal = safe.show.plane == ShowPlane::kHorizontal;
  auto project = [horizontal](const Eigen::Vector3d& p) {
    return horizontal ? Eigen::Vector2d(p.x(), p.y()) : Eigen::Vector2d(p.x(), p.z());
  };
  Eigen::Vector2d lo = Eigen::Vector2d::Constant(std::numeric_limits<double>::infinity());
  Eigen::Vector2d hi = -lo;
  for (int f = 0; f < log.frame_count; ++f) {
    for (int d = 0; d < log.drone_count; ++d) {
      if (!log.Airborne(f, d)) continue;
      const Eigen::Vector2d q = project(log.Position(f, d));
      lo = lo.cwiseMin(q);
      hi = hi.cwiseMax(q);
    }
  }
  if (!lo.allFinite()) return svgs;
  const Eigen::Vector2d pad = 0.05 * (hi - lo).cwiseMax(0.1);
  lo -= pad;
  hi += pad;
  for (int k = 0; k < count; ++k) {
    // Spread over the middle of the show, where the formation is up.
    const double share = 0.3 + 0.4 * (count == 1 ? 0.5 : static_cast<double>(k) / (count - 1));
    const double t = share * safe.show.duration_s;
    const int frame =
        std::clamp(static_cast<int>(std::lround((t - log.start_time_s) * log.rate_hz)), 0,
                   log.frame_count - 1);
    std::vector<ScatterPoint> points;
    for (int d = 0; d < log.drone_count; ++d) {
      if (!log.Airborne(frame, d)) continue;
      ScatterPoint p;
      p.xy = project(log.Position(frame, d));
      // The LED colour the drone shows when its (delayed) programme reaches this frame.
      const Rgb rgb = safe.show.drones[static_cast<std::size_t>(d)].leds.ColourAt(
          log.TimeOf(frame) - log.command_latency_s);
      p.rgb = rgb;
      p.lit = rgb[0] > 0 || rgb[1] > 0 || rgb[2] > 0;
      points.push_back(p);
    }
    svgs.push_back(Scatter(points, lo, hi,
                           std::string(horizontal ? "top view" : "audience view") +
                               ", t = " + FormatNumber(log.TimeOf(frame), 4) + " s"));
  }
  return svgs;
}

}  // namespace

Expected<ReportResult> BuildReport(const ReportInputs& in, const ReportParams& params,
                                   const Progress& progress) {
  if (auto ok = params.Validate(); !ok) return tl::unexpected(ok.error());
  ReportResult result;
  std::vector<std::string> notes = in.notes;
  nlohmann::json& m = result.metrics;
  m = {{"format", kFormat}, {"version", kVersion}, {"title", in.title}};
  Sections html;

  const Envelope envelope = ResolveEnvelope(in, params);
  FlightMetricsParams fp;
  fp.lag.min_lag_s = params.min_lag_s;
  fp.lag.max_lag_s = params.max_lag_s;
  fp.lag.step_s = params.lag_step_s;
  fp.footprint.radius_m = params.footprint_radius_m;
  fp.footprint.height_m = params.footprint_height_m;
  fp.envelope_xy_m = envelope.xy_m;
  fp.envelope_z_m = envelope.z_m;
  fp.figure3_points = params.figure3_points;

  if (in.prompt) {
    m["prompt"] = *in.prompt;
    std::vector<std::pair<std::string, std::string>> rows;
    Flatten(*in.prompt, "", rows);
    html.prompt = KeyValueTable(rows);
  } else {
    m["prompt"] = nullptr;
  }

  if (in.safe_show) {
    const Show& show = in.safe_show->show;
    m["show"] = {{"drones", show.DroneCount()},
                 {"duration_s", show.duration_s},
                 {"vehicle_preset", show.vehicle_preset},
                 {"plane", std::string(ShowPlaneName(show.plane))},
                 {"control_rate_hz", in.safe_show->control_rate_hz}};
  } else {
    m["show"] = nullptr;
  }

  // Figure 4 D and Figure 3 need the reference and the flight.
  if (in.safe_show && in.flight_log) {
    auto flight =
        ComputeFlightMetrics(in.safe_show->show, *in.flight_log, fp, progress.Sub(0.0, 0.9));
    if (!flight && flight.error().code == ErrorCode::kCancelled) {
      return tl::unexpected(flight.error());
    }
    if (!flight) {
      notes.push_back("The flight metrics could not be computed: " + flight.error().message);
    } else {
      result.flight = *flight;
    }
  } else {
    notes.push_back(std::string("Figure 4 D, Figure 3 and the contact check need both the safe "
                                "show and the simulated flight; missing: ") +
                    (in.safe_show ? "" : "safe show ") + (in.flight_log ? "" : "flight log"));
  }
  if (result.flight) {
    const FlightMetrics& f = *result.flight;
    m["figure4d"] = {
        {"mean_reference_speed_mps", f.mean_reference_speed_mps},
        {"rmse_cm", f.lag.rmse_m * kCmPerM},
        {"lag_adjusted_rmse_cm", f.lag.adjusted_rmse_m * kCmPerM},
        {"lag_s", f.lag.lag_s},
        {"min_distance_flown_cm", Number(f.min_distance_flown.distance_m * kCmPerM)},
        {"min_distance_reference_cm", Number(f.min_distance_reference.distance_m * kCmPerM)},
        {"median_nn_distance_flown_cm", Number(f.median_nn_distance_flown_m * kCmPerM)},
        {"median_nn_distance_reference_cm", Number(f.median_nn_distance_reference_m * kCmPerM)},
        {"tracking_samples", f.lag.samples},
        {"min_distance_flown", ToJson(f.min_distance_flown)},
        {"min_distance_reference", ToJson(f.min_distance_reference)}};
    nlohmann::json t = nlohmann::json::array(), flown = nlohmann::json::array(),
                   ref = nlohmann::json::array();
    for (const Figure3Point& p : f.figure3) {
      t.push_back(p.normalised_time);
      flown.push_back(Number(p.flown));
      ref.push_back(Number(p.reference));
    }
    m["figure3"] = {
        {"envelope_xy_m", envelope.xy_m},
        {"envelope_z_m", envelope.z_m},
        {"envelope_source", envelope.source},
        {"min_normalised_distance_flown", Number(f.min_normalised_distance_flown)},
        {"min_normalised_distance_reference", Number(f.min_normalised_distance_reference)},
        {"normalised_time", t},
        {"flown", flown},
        {"reference", ref}};
    nlohmann::json list = nlohmann::json::array();
    std::vector<std::vector<std::string>> contact_rows;
    for (const Contact& c : f.contacts) {
      list.push_back({{"drone", c.drone},
                      {"other_drone", c.other_drone},
                      {"first_time_s", c.time_s},
                      {"min_distance_cm", c.distance_m * kCmPerM},
                      {"samples", c.samples}});
      contact_rows.push_back({std::to_string(c.drone), std::to_string(c.other_drone),
                              FormatNumber(c.time_s, 4), Cm(c.distance_m),
                              std::to_string(c.samples)});
    }
    m["contacts"] = {{"footprint_radius_m", params.footprint_radius_m},
                     {"footprint_height_m", params.footprint_height_m},
                     {"contact_samples", f.contact_count},
                     {"contact_pairs", f.contact_pairs},
                     {"pairs", list}};

    html.figure4d =
        Table({"V̂μ (m/s)", "RMSE (cm)", "RMSE_adj (cm)", "t_lag (s)", "l_min (cm)", "l̂_min (cm)",
               "l_nn,med (cm)", "l̂_nn,med (cm)"},
              {{FormatNumber(f.mean_reference_speed_mps, 4), Cm(f.lag.rmse_m),
                Cm(f.lag.adjusted_rmse_m), FormatNumber(f.lag.lag_s, 3),
                Cm(f.min_distance_flown.distance_m), Cm(f.min_distance_reference.distance_m),
                Cm(f.median_nn_distance_flown_m), Cm(f.median_nn_distance_reference_m)}});
    html.figure4d +=
        "<p class=\"muted\">Flown = simulated positions; reference = the safe trajectories. "
        "Closest flown pair: drones " +
        std::to_string(f.min_distance_flown.drone) + " and " +
        std::to_string(f.min_distance_flown.other_drone) +
        " at t = " + FormatNumber(f.min_distance_flown.time_s, 4) + " s. " +
        std::to_string(f.lag.samples) + " samples compared.</p>";

    ChartSeries flown_series{"flown", "#1f77b4", false, {}};
    ChartSeries ref_series{"reference", "#7f7f7f", true, {}};
    double y_max = 1.5;
    for (const Figure3Point& p : f.figure3) {
      flown_series.points.emplace_back(p.normalised_time, p.flown);
      ref_series.points.emplace_back(p.normalised_time, p.reference);
      for (double v : {p.flown, p.reference}) {
        if (std::isfinite(v)) y_max = std::max(y_max, std::min(v * 1.1, 6.0));
      }
    }
    LineChartOptions chart;
    chart.title = "Minimum inter-drone distance over the show (Figure 3)";
    chart.x_label = "normalised show time t / T";
    chart.y_label = "min distance / allowed";
    chart.x_max = std::max(1.0, f.figure3.empty() ? 1.0 : f.figure3.back().normalised_time);
    chart.y_max = y_max;
    chart.reference_y = 1.0;
    chart.reference_label = "allowed minimum";
    html.figure3 = LineChart({flown_series, ref_series}, chart);
    html.figure3 += "<p class=\"muted\">Distance normalised by the envelope (" +
                    FormatNumber(envelope.xy_m) + " m in xy, " + FormatNumber(envelope.z_m) +
                    " m in z, from the " + HtmlEscape(envelope.source) +
                    "): 1 is the minimum the safety filter allows. Minimum flown " +
                    FormatNumber(f.min_normalised_distance_flown) + ", reference " +
                    FormatNumber(f.min_normalised_distance_reference) +
                    ". Values above the plot's top are clipped.</p>";

    html.contacts =
        f.contact_count == 0
            ? "<p class=\"ok\">No simulated contact: no two flying drones' footprints "
              "(radius " +
                  FormatNumber(params.footprint_radius_m) + " m, height " +
                  FormatNumber(params.footprint_height_m) + " m) overlapped.</p>"
            : "<p class=\"bad\">" + std::to_string(f.contact_pairs) + " pairs of drones touched (" +
                  std::to_string(f.contact_count) + " samples).</p>" +
                  Table({"drone", "other drone", "first contact (s)", "closest (cm)", "samples"},
                        contact_rows);
    if (f.contact_count > 0) {
      const Contact& c = f.contacts.front();
      result.diagnostics.push_back(Diagnostic{
          Severity::kError, "report.contact", c.drone, c.time_s,
          "simulated drones " + std::to_string(c.drone) + " and " + std::to_string(c.other_drone) +
              " touched at t = " + FormatNumber(c.time_s, 4) + " s (" +
              std::to_string(f.contact_pairs) + " pairs in all); increase the safety envelope"});
    }
    for (const std::string& svg :
         FormationSnapshots(*in.safe_show, *in.flight_log, params.formation_snapshots)) {
      html.stills += "<figure>" + svg + "</figure>";
    }
  } else {
    m["figure4d"] = nullptr;
    m["figure3"] = nullptr;
    m["contacts"] = nullptr;
  }
  progress.Report(0.9, "metrics");

  // Figure 6: runtime per stage from the pipeline's manifests.
  {
    nlohmann::json stages = nlohmann::json::array();
    double total = 0.0;
    for (const StageTiming& t : in.timings) total += t.seconds;
    std::vector<Bar> bars;
    std::vector<std::vector<std::string>> rows;
    for (const StageTiming& t : in.timings) {
      stages.push_back({{"stage", t.stage}, {"backend", t.backend}, {"seconds", t.seconds}});
      const double share = total > 0.0 ? 100.0 * t.seconds / total : 0.0;
      bars.push_back({t.stage, t.seconds, FormatNumber(t.seconds) + " s"});
      rows.push_back({t.stage, t.backend, FormatNumber(t.seconds, 4), FormatNumber(share, 3)});
    }
    m["figure6"] = {{"stages", stages}, {"total_s", total}};
    if (in.timings.empty()) {
      notes.push_back("No stage timings were available (Figure 6).");
    } else {
      html.figure6 = BarChart(bars, "Runtime per stage (Figure 6)", "seconds (this machine)") +
                     Table({"stage", "backend", "seconds", "share of total (%)"}, rows) +
                     "<p class=\"muted\">Total " + FormatNumber(total, 4) +
                     " s, as recorded by the pipeline when each artifact was computed.</p>";
    }
  }

  if (in.track_metrics) {
    m["tracking_metrics"] = *in.track_metrics;
    std::vector<std::pair<std::string, std::string>> rows;
    Flatten(*in.track_metrics, "", rows);
    html.tracker = KeyValueTable(rows);
  } else {
    m["tracking_metrics"] = nullptr;
    notes.push_back("The track artifact has no track_metrics.json; tracker metrics are omitted.");
  }

  if (in.certificate) {
    const SafetyCertificate& c = *in.certificate;
    m["safety_certificate"] = c;
    auto extreme = [](const Extreme& e, const std::string& unit) {
      std::string s = FormatNumber(e.value, 4) + unit;
      if (e.drone >= 0) s += " (drone " + std::to_string(e.drone);
      if (e.other_drone >= 0) s += " and " + std::to_string(e.other_drone);
      if (e.drone >= 0) s += ", t = " + FormatNumber(e.time_s, 4) + " s)";
      return s;
    };
    html.certificate =
        std::string(c.passed ? "<p class=\"ok\">Certificate passed.</p>"
                             : "<p class=\"bad\">Certificate FAILED.</p>") +
        KeyValueTable({{"method", c.method},
                       {"min envelope distance (normalised)", extreme(c.min_envelope_distance, "")},
                       {"max speed", extreme(c.max_speed_mps, " m/s") + " / limit " +
                                         FormatNumber(c.limits.max_speed_mps) + " m/s"},
                       {"max acceleration", extreme(c.max_accel_mps2, " m/s²") + " / limit " +
                                                FormatNumber(c.limits.max_accel_mps2) + " m/s²"},
                       {"min geofence margin", extreme(c.min_geofence_margin_m, " m")},
                       {"envelope", FormatNumber(c.limits.envelope_radius_xy_m) + " m (xy), " +
                                        FormatNumber(c.limits.envelope_radius_z_m) + " m (z)"},
                       {"trajectories hash", c.trajectories_hash},
                       {"diagnostics", std::to_string(c.diagnostics.size())}});
  } else {
    m["safety_certificate"] = nullptr;
    notes.push_back("The safety artifact has no safety_certificate.json.");
  }

  if (in.flight_log) {
    const FlightLog& log = *in.flight_log;
    m["simulation"] = {{"vehicle_model", log.vehicle_model},
                       {"physics_rate_hz", log.physics_rate_hz},
                       {"log_rate_hz", log.rate_hz},
                       {"command_latency_s", log.command_latency_s},
                       {"position_noise_m", log.position_noise_m},
                       {"velocity_noise_mps", log.velocity_noise_mps},
                       {"frames", log.frame_count},
                       {"drones", log.drone_count}};
    html.simulation = KeyValueTable(
        {{"vehicle model", log.vehicle_model},
         {"physics rate", FormatNumber(log.physics_rate_hz, 4) + " Hz"},
         {"log rate", FormatNumber(log.rate_hz, 4) + " Hz"},
         {"command latency", FormatNumber(log.command_latency_s) + " s"},
         {"position / velocity estimate noise", FormatNumber(log.position_noise_m) + " m / " +
                                                    FormatNumber(log.velocity_noise_mps) + " m/s"},
         {"drones x frames",
          std::to_string(log.drone_count) + " x " + std::to_string(log.frame_count)}});
  } else {
    m["simulation"] = nullptr;
  }

  std::string image_stills;
  for (const Still& still : in.stills) {
    if (still.png.empty()) continue;
    image_stills += "<figure><img alt=\"" + HtmlEscape(still.caption) +
                    "\" src=\"data:image/png;base64," + Base64(still.png) + "\"><figcaption>" +
                    HtmlEscape(still.caption) + "</figcaption></figure>";
  }
  m["notes"] = notes;
  for (const std::string& note : notes) {
    result.diagnostics.push_back(
        Diagnostic{Severity::kWarning, "report.missing", std::nullopt, std::nullopt, note});
  }

  std::string& h = result.html;
  h = "<!DOCTYPE html>\n<html lang=\"en\"><head><meta charset=\"utf-8\"><title>" +
      HtmlEscape(in.title) + "</title><style>" + kStyle + "</style></head><body>";
  h += "<h1>" + HtmlEscape(in.title) + "</h1>";
  if (in.safe_show) {
    const Show& show = in.safe_show->show;
    h += "<p class=\"muted\">" + std::to_string(show.DroneCount()) + " drones, " +
         FormatNumber(show.duration_s, 4) + " s, vehicle preset " +
         HtmlEscape(show.vehicle_preset) + ", " + std::string(ShowPlaneName(show.plane)) +
         " show plane.</p>";
  }
  for (const std::string& note : notes) h += "<div class=\"note\">" + HtmlEscape(note) + "</div>";
  if (!image_stills.empty() || !html.stills.empty()) {
    h += "<h2>Preview stills</h2><div class=\"stills\">" + image_stills + html.stills + "</div>";
  }
  if (!html.figure4d.empty()) {
    h += "<h2>Tracking and distances (Figure 4 D)</h2>" + html.figure4d;
  }
  if (!html.contacts.empty()) h += "<h2>Physical contact check</h2>" + html.contacts;
  if (!html.figure3.empty()) h += "<h2>Minimum distance over time (Figure 3)</h2>" + html.figure3;
  if (!html.figure6.empty()) h += "<h2>Runtime per stage (Figure 6)</h2>" + html.figure6;
  if (!html.certificate.empty()) h += "<h2>Safety certificate</h2>" + html.certificate;
  if (!html.tracker.empty()) h += "<h2>Tracker metrics</h2>" + html.tracker;
  if (!html.simulation.empty()) h += "<h2>Simulation</h2>" + html.simulation;
  if (!html.prompt.empty()) h += "<h2>Structured prompt</h2>" + html.prompt;
  h += "<p class=\"muted\">Written by SWAN Studio's report stage; metrics.json holds the same "
       "numbers.</p></body></html>\n";

  result.diagnostics.push_back(Diagnostic{
      Severity::kInfo, "report.summary", std::nullopt, std::nullopt,
      result.flight ? "RMSE_adj " + Cm(result.flight->lag.adjusted_rmse_m) + " cm at lag " +
                          FormatNumber(result.flight->lag.lag_s) + " s; " +
                          std::to_string(result.flight->contact_pairs) + " contact pairs"
                    : "report written without flight metrics"});
  progress.Report(1.0, "report");
  return result;
}

}  // namespace swan::report
