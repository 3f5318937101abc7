// Exporting a SafeShow to the formats drones and their tools load (DESIGN.md §1, issue 10;
// byte layouts in reference/crazyflie-skybrush-formats.md), verified after encoding.
//
// Formats (each in its own folder of the export):
//  - crazyflie/: per drone `drone_NNNN/trajectory.bin` (raw poly4d when the fit needs at most 31
//    pieces, else the compressed Bezier format with its terminator, which must leave 4 bytes of
//    the 4096-byte memory for Skybrush's CRC prefix), `lights.bin` (Skybrush light bytecode) and
//    `leds.csv` (the stock-firmware LED parameter schedule); `manifest.json` says per drone which
//    encoding, its DEFINE_TRAJECTORY type, the show time at which to start the trajectory
//    (start_time_s), the home pad and the sizes.
//  - crazyswarm2/: per drone `drone_NNNN.csv` (duration + 8 coefficients of x, y, z, yaw per
//    piece, the same pieces as poly4d) and `crazyflies.yaml` (initial positions, radio URIs),
//    plus `manifest.json` with each drone's start time.
//  - skyc/: `show.skyc`, a ZIP whose show.json holds every drone's Bezier trajectory (times
//    relative to takeoffTime = the drone's start time), light programme (base64 bytecode played
//    from show time 0), home position and the preset's validation settings.
//  - csv/: per drone `drone_NNNN.csv` with rows `t,x,y,z,r,g,b` at csv_rate_hz over the whole
//    show, and `manifest.json`.
// Every format folder also holds `safety_certificate.json`, and the export root `export.json`
// sums up sizes, fit errors and verdicts.
//
// Trajectory time base: each drone's trajectory covers its flight window, from the start of its
// first non-ground phase to the end of its last one (the whole show for a drone that never
// flies); before it the drone sits at the trajectory's first point (its pad), after it the end
// point is held, as the firmware does.
//
// Verification, fail closed: every file is decoded again by this module's decoders (the
// firmware's float32 evaluation for Crazyflie trajectories, the players' semantics for LEDs),
// the decoded trajectories are compared with the SafeShow's paths (the fit error: the largest
// distance at 100 Hz over each flight window) and handed to the safety verifier. When a fit error
// exceeds max_fit_error_m, a colour error exceeds led_tolerance_levels + 1, or a certificate does
// not pass, ExportShow fails (kInfeasible) naming the format, drones and times, and nothing is
// returned to write.
#pragma once

#include <filesystem>
#include <functional>
#include <nlohmann/json.hpp>
#include <optional>
#include <span>
#include <string>
#include <string_view>
#include <vector>

#include "core/common/diagnostic.h"
#include "core/common/error.h"
#include "core/common/params.h"
#include "core/common/progress.h"
#include "core/model/safe_show.h"
#include "core/model/safety_certificate.h"

namespace swan::export_ {

enum class ExportFormat { kCrazyflie, kCrazyswarm2, kSkyc, kCsv };

inline constexpr std::array<ExportFormat, 4> kAllExportFormats = {
    ExportFormat::kCrazyflie, ExportFormat::kCrazyswarm2, ExportFormat::kSkyc, ExportFormat::kCsv};

// "crazyflie", "crazyswarm2", "skyc", "csv".
std::string_view ExportFormatName(ExportFormat format);
std::optional<ExportFormat> ParseExportFormat(std::string_view name);

struct ExportParams {
  // Largest distance between an exported (decoded) trajectory and the SafeShow path.
  double max_fit_error_m = 0.01;
  // Largest per-channel difference between the exported LED programme and the LedTrack, in
  // 8-bit levels (the decoded check allows one more level for the players' rounding).
  int led_tolerance_levels = 4;
  // Sample rate of the csv format.
  double csv_rate_hz = 10.0;
  // Crazyswarm2 radio URIs: radio://<drone / drones_per_radio>/<channel>/2M/E7E7E7E7<id hex>.
  int radio_channel = 80;
  int drones_per_radio = 16;

  // kInvalidParams naming the field.
  [[nodiscard]] Expected<void> Validate() const;
};

const ParamTable<ExportParams>& ExportParamTable();

// The safety verifier run on the decoded trajectories. `show`: the SafeShow's show with each
// drone's path replaced by the decoded one (LEDs, phases, pads and preset unchanged). `samples`
// (for the sampled csv format; when empty, `show` gets the samples as piecewise-linear paths):
// positions[k] holds every drone's position at t0_s + k * dt_s.
struct Verifier {
  std::function<Expected<SafetyCertificate>(const Show& decoded, const Progress& progress)> show;
  std::function<Expected<SafetyCertificate>(const Show& decoded,
                                            const std::vector<Eigen::Matrix3Xd>& positions,
                                            double t0_s, double dt_s, const Progress& progress)>
      samples;
};

// Float32 noise allowed in decoded trajectories: the least jump accepted where raw poly4d pieces
// meet (closed before verification; the allowance grows with the coefficients' rounding bound,
// and compressed pieces, whose exact curves meet by construction, are bounded by the fit error;
// see export.cc CloseFloatJumps) and the geofence slack of DefaultVerifier.
inline constexpr double kFloatNoiseM = 1e-4;

// safety::VerifyShow / VerifySamples (core/safety/verify/verify.h) with the limits of the show's
// vehicle preset (kInvalidParams for an unknown preset), the geofence widened by kFloatNoiseM on
// every side (float32 trajectories that land on the z = 0 floor dip below it by micrometres).
Verifier DefaultVerifier();

struct ExportFile {
  std::string path;  // relative to the export folder, forward slashes
  std::string bytes;
};

struct FormatSummary {
  ExportFormat format = ExportFormat::kCrazyflie;
  std::size_t total_bytes = 0;  // of this format's files, its certificate included
  double max_fit_error_m = 0.0;
  int worst_fit_drone = -1;
  double worst_fit_time_s = 0.0;
  int max_colour_error_levels = 0;
  SafetyCertificate certificate;
  nlohmann::json details = nlohmann::json::object();
};

struct ExportResult {
  std::vector<ExportFile> files;
  std::vector<FormatSummary> formats;
  Diagnostics diagnostics;

  // The export.json summary.
  [[nodiscard]] nlohmann::json Summary() const;
};

// Encodes `safe` in `formats`, decodes and verifies every file (see above). kInvalidParams for
// invalid params, kInvalidArgument for an invalid show, kInfeasible when a drone does not fit
// the Crazyflie memory (the message says what to change) or verification fails, kCancelled.
Expected<ExportResult> ExportShow(const SafeShow& safe, std::span<const ExportFormat> formats,
                                  const ExportParams& params, const Verifier& verify,
                                  const Progress& progress = {});

// Writes every file of `result` under `dir` atomically (core/common/atomic_file.h), then
// export.json. kIo naming the file; kCancelled.
Expected<void> WriteExport(const ExportResult& result, const std::filesystem::path& dir,
                           const Progress& progress = {});

// ---- Decoders of the exported files (used by ExportShow's verification, tests and fuzzers) ----

// A Crazyflie trajectory.bin in either encoding (`compressed` selects), as a path over show time
// starting at `start_time_s` and covering [0, show_end_s] (constant before the start, end point
// held after). kCorruptData for malformed bytes.
Expected<PiecewisePolynomial> DecodeCrazyflieTrajectory(std::span<const std::uint8_t> bytes,
                                                        bool compressed, double start_time_s,
                                                        double show_end_s);
// A Crazyswarm2 trajectory CSV as a path over show time (as above).
Expected<PiecewisePolynomial> DecodeCrazyswarm2Csv(std::string_view text, double start_time_s,
                                                   double show_end_s);
// A csv-format drone file: the samples as a piecewise-linear path, and the colours (steps at the
// sample times). kCorruptData for malformed text.
struct CsvTrack {
  PiecewisePolynomial path;
  LedTrack leds;
};
Expected<CsvTrack> DecodeSampleCsv(std::string_view text);
// A .skyc archive: per drone, the trajectory (show time) and the light programme, in file order.
struct SkycDrone {
  PiecewisePolynomial path;
  LedTrack leds;
  Eigen::Vector3d home_m = Eigen::Vector3d::Zero();
};
Expected<std::vector<SkycDrone>> DecodeSkyc(std::span<const std::uint8_t> bytes, double show_end_s);

}  // namespace swan::export_
