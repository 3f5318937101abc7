// Exporting a SafeShow to the formats drones and their tools load (DESIGN.md §1, issue 10;
// byte layouts in reference/crazyflie-skybrush-formats.md), verified after encoding.
//
// Formats (each in its own folder of the export):
//  - crazyflie/: per drone its trajectory (see "Trajectory parts" below), `lights.bin` (Skybrush
//    light bytecode) and `leds.csv` (the stock-firmware LED parameter schedule); `manifest.json`
//    (format "swan-crazyflie-export", version 2) says per drone which encoding, its
//    DEFINE_TRAJECTORY type, the show time at which to start the trajectory (start_time_s), the
//    home pad, the sizes, and its `parts`.
//  - crazyswarm2/: per drone `drone_NNNN.csv` (duration + 8 coefficients of x, y, z, yaw per
//    piece, the same pieces as poly4d, never split) and `crazyflies.yaml` (initial positions,
//    radio URIs), plus `manifest.json` with each drone's start time.
//  - skyc/: `show.skyc`, a ZIP whose show.json holds every drone's Bezier trajectory (times
//    relative to takeoffTime = the drone's start time), light programme (base64 bytecode played
//    from show time 0), home position and the preset's validation settings.
//  - csv/: per drone `drone_NNNN.csv` with rows `t,x,y,z,r,g,b` at csv_rate_hz over the whole
//    show, and `manifest.json`.
// Every format folder also holds `safety_certificate.json`, and the export root `export.json`
// (format "swan-export", version 2) sums up, per requested format, its status ("passed" or
// "failed"), the failure's reason and drones, sizes, fit errors and verdicts.
//
// Trajectory time base: each drone's trajectory covers its flight window, from the start of its
// first non-ground phase to the end of its last one (the whole show for a drone that never
// flies); before it the drone sits at the trajectory's first point (its pad), after it the end
// point is held, as the firmware does.
//
// Trajectory parts (crazyflie): a drone whose fit fits the 4096-byte memory in one piece list
// (raw poly4d when it needs at most 31 pieces, else the compressed format with its terminator
// in at most 4092 bytes, leaving 4 for Skybrush's CRC prefix) has one part,
// `drone_NNNN/trajectory.bin`, uploaded at byte offset 4 (manifest key "trajectory" names it).
// A longer flight is cut at segment boundaries into consecutive parts
// `drone_NNNN/trajectory_part_KKK.bin` (no "trajectory" key, so a reader that knows no parts
// refuses it instead of flying the first one), each at most 2044 bytes (kMaxPartBytes), in the
// compressed format when every coordinate of the drone lies within its +-32.767 m, else raw
// poly4d (15 pieces a part; float coordinates have no such limit). Part k is uploaded at byte
// offset (k % 2) * 2048 + 4 (the memory is double-buffered: while part k flies, part k + 1 sits
// in the other slot, and part k + 2 can be uploaded into part k's slot once part k + 1 has
// started), defined as trajectory id k % 2 with its own type and piece count, and started
// (absolute position, timescale 1) at its start_time_s, the end time of part k - 1; it begins
// exactly where part k - 1 ends (the compressed start point is the previous part's last
// millimetre point). Swapping parts in flight is the uploader's job (it has the duration of
// part k + 1 to upload part k + 2: the shortest such duration is the format's details
// "min_inner_part_duration_s"); Skybrush's on-board show, which plays trajectory 0 only, cannot
// fly a drone with more than one part. Every part is decoded again, and the parts'
// concatenation is what is compared with the SafeShow path and certified.
// Manifest entry per part: file, encoding, define_trajectory_type, trajectory_id,
// memory_offset_bytes, bytes, pieces, start_time_s, duration_s.
//
// Verification, fail closed: every file is decoded again by this module's decoders (the
// firmware's float32 evaluation for Crazyflie trajectories, the players' semantics for LEDs),
// the decoded trajectories are compared with the SafeShow's paths (the fit error: the largest
// distance at 100 Hz over each flight window) and handed to the safety verifier. A format fails
// when a fit error exceeds max_fit_error_m, a colour error exceeds led_tolerance_levels + 1, a
// certificate does not pass, or a drone does not fit the format (a light programme longer than
// the Crazyflie's 4092 bytes of light memory, or the player's 65535 for .skyc; a path the fit
// cannot follow). A failed format writes none of its files: its status (FormatSummary::passed
// false, `failure` naming the drones, times and what to change, `failed_drones`) is all the
// export holds of it, while every format that passed is returned to write. ExportShow fails
// only when the show or params are invalid, on cancel, or on a fault that is not the show's
// (a verifier error, an encoder bug); the caller decides what a partial export means
// (ExportResult::Failure).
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

// A drone that made its format fail, and when (show time; nullopt when the fault has no time).
struct DroneFault {
  int drone = -1;
  std::optional<double> time_s;
};

struct FormatSummary {
  ExportFormat format = ExportFormat::kCrazyflie;
  // false: nothing of this format is in ExportResult::files; `failure` says why (a sentence
  // naming the drones, times and what to change), `failed_drones` which drones (all of them,
  // not only the ones named), and the numbers below are those measured before it failed.
  bool passed = true;
  std::string failure;
  std::vector<DroneFault> failed_drones;
  std::size_t total_bytes = 0;  // of this format's files, its certificate included
  double max_fit_error_m = 0.0;
  int worst_fit_drone = -1;
  double worst_fit_time_s = 0.0;
  int max_colour_error_levels = 0;
  SafetyCertificate certificate;
  nlohmann::json details = nlohmann::json::object();
};

struct ExportResult {
  std::vector<ExportFile> files;       // of the formats that passed only
  std::vector<FormatSummary> formats;  // every requested format, passed or not, in format order
  // Warnings, and one error-severity "export.format-failed" per failed format (its failure, the
  // drone when only one failed).
  Diagnostics diagnostics;

  [[nodiscard]] bool AllPassed() const;
  [[nodiscard]] bool AnyPassed() const;
  // kInfeasible naming every failed format, why and what to change, and the formats that were
  // written; nullopt when every format passed.
  [[nodiscard]] std::optional<Error> Failure() const;
  // The export.json summary: {"format": "swan-export", "version": 2, "passed": bool,
  // "failed_formats": [names], "formats": [{"format", "status": "passed" | "failed",
  // "failure" (failed only), "failed_drones": [{"drone", "time_s"?}], "total_bytes",
  // "max_fit_error_m", "worst_fit_drone", "worst_fit_time_s", "max_colour_error_levels",
  // "certificate_passed", "min_envelope_distance", "max_speed_mps", "max_accel_mps2",
  // "details"}]}.
  [[nodiscard]] nlohmann::json Summary() const;
};

// Encodes `safe` in `formats`, decodes and verifies every file (see above); a format that fails
// is reported in its FormatSummary, not as an error. kInvalidParams for invalid params,
// kInvalidArgument for an invalid show, kCancelled, and the verifier's own errors.
Expected<ExportResult> ExportShow(const SafeShow& safe, std::span<const ExportFormat> formats,
                                  const ExportParams& params, const Verifier& verify,
                                  const Progress& progress = {});

// Writes every file of `result` under `dir` atomically (core/common/atomic_file.h), then
// export.json. The folder of a format that failed is removed first (`dir`/<format name>), so
// files of an earlier export are never taken for this one's. kIo naming the file; kCancelled.
Expected<void> WriteExport(const ExportResult& result, const std::filesystem::path& dir,
                           const Progress& progress = {});

// ---- Decoders of the exported files (used by ExportShow's verification, tests and fuzzers) ----

// A Crazyflie trajectory.bin in either encoding (`compressed` selects), as a path over show time
// starting at `start_time_s` and covering [0, show_end_s] (constant before the start, end point
// held after). kCorruptData for malformed bytes.
Expected<PiecewisePolynomial> DecodeCrazyflieTrajectory(std::span<const std::uint8_t> bytes,
                                                        bool compressed, double start_time_s,
                                                        double show_end_s);
// Consecutive trajectory parts (see "Trajectory parts" above) as one path over show time: part
// k is evaluated from its start_time_s (times increasing) until part k + 1 starts, the last
// part's end point is held. kCorruptData for malformed bytes (naming the part) or start times
// that do not increase, kInvalidArgument for no parts.
struct CrazyfliePartBytes {
  std::span<const std::uint8_t> bytes;
  bool compressed = false;
  double start_time_s = 0.0;
};
Expected<PiecewisePolynomial> DecodeCrazyflieParts(std::span<const CrazyfliePartBytes> parts,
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
