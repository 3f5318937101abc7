#include "core/export/export.h"

#include <tbb/parallel_for.h>

#include <algorithm>
#include <charconv>
#include <cmath>
#include <cstdio>
#include <limits>
#include <mutex>

#include "core/common/atomic_file.h"
#include "core/common/text_lines.h"
#include "core/export/crazyflie_format.h"
#include "core/export/light_program.h"
#include "core/export/trajectory_fit.h"
#include "core/export/zip.h"
#include "core/model/vehicle_preset.h"

namespace swan::export_ {
namespace {

// The Crazyflie high-level commander evaluates trajectories at 100 Hz (reference §2.4); the
// fit error is measured at that rate.
constexpr double kFitCheckRateHz = 100.0;
// Room left inside the bound for quantisation (0.5 mm per coordinate in the compressed format,
// 0.005 mm in .skyc) and float32 evaluation.
constexpr double kQuantisationMarginM = 0.0015;
// The decoded LED check allows one level more than the tolerance for the players' rounding.
constexpr int kColourRoundingLevels = 1;
// .skyc coordinates are written rounded to 0.01 mm: coarser rounding keeps show.json smaller,
// but 0.1 mm moved the acceleration of 0.2 s Bezier segments by up to 0.4 m/s^2 (a decoded
// show failed its certificate at 3.24 m/s^2, limit 2.83).
constexpr double kSkycResolutionM = 1e-5;
// Drones named in one error message at most.
constexpr int kMaxNamedDrones = 8;

std::string DroneName(int k) {
  char buffer[32];
  std::snprintf(buffer, sizeof(buffer), "drone_%04d", k);
  return buffer;
}

std::string Fixed(double v, int digits) {
  char buffer[64];
  std::snprintf(buffer, sizeof(buffer), "%.*f", digits, v);
  return buffer;
}

std::string Float9(double v) {
  char buffer[64];
  std::snprintf(buffer, sizeof(buffer), "%.9g", v);
  return buffer;
}

// [begin, end] of the drone's non-ground phases; the whole path range if it never flies.
struct Window {
  double begin_s = 0.0;
  double end_s = 0.0;
  bool flies = false;
};

Window FlightWindow(const DroneTrack& drone) {
  Window w;
  for (const PhaseSpan& span : drone.phases) {
    if (span.phase == FlightPhase::kGround) continue;
    if (!w.flies) w.begin_s = span.begin_s;
    w.end_s = span.end_s;
    w.flies = true;
  }
  const double lo = drone.path.StartTime();
  const double hi = drone.path.EndTime();
  if (!w.flies) return Window{lo, hi, false};
  w.begin_s = std::clamp(w.begin_s, lo, hi);
  w.end_s = std::clamp(w.end_s, w.begin_s, hi);
  return w;
}

// A degree-7 path over show time from pieces in local time, starting at start_time_s, constant
// at `start` before and at the end point after, covering [min(0, start), show_end].
PiecewisePolynomial PathFromPieces(std::span<const Poly4dPiece> pieces,
                                   const Eigen::Vector3d& start, double start_time_s,
                                   double show_end_s) {
  constexpr int kDeg = 7;
  std::vector<double> breaks;
  std::vector<double> coeffs;
  const auto add_constant = [&](const Eigen::Vector3d& p) {
    for (int axis = 0; axis < 3; ++axis) {
      coeffs.push_back(p[axis]);
      for (int k = 1; k <= kDeg; ++k) coeffs.push_back(0.0);
    }
  };
  const double lo = std::min(0.0, start_time_s);
  breaks.push_back(lo);
  if (start_time_s > lo) {
    add_constant(start);
    breaks.push_back(start_time_s);
  }
  double t = start_time_s;
  Eigen::Vector3d end = start;
  for (const Poly4dPiece& piece : pieces) {
    if (!(piece.duration_s > 0.0f)) continue;
    for (std::size_t axis = 0; axis < 3; ++axis) {
      for (float c : piece.coefficients[axis]) coeffs.push_back(c);
    }
    t += piece.duration_s;
    breaks.push_back(t);
    end = EvaluatePoly4d(std::span<const Poly4dPiece>(&piece, 1), piece.duration_s).cast<double>();
  }
  const double hi = std::max(show_end_s, t + 1e-3);
  if (breaks.size() == 1 || hi > t) {
    add_constant(end);
    breaks.push_back(breaks.size() == 1 ? std::max(hi, lo + 1e-3) : hi);
  }
  return PiecewisePolynomial(kDeg, std::move(breaks), std::move(coeffs));
}

struct FitError {
  double value = 0.0;
  double time_s = 0.0;
};

template <typename Fn>
FitError MeasureFitError(const PiecewisePolynomial& path, const Window& w, Fn&& decoded) {
  FitError worst;
  const int n = std::max(1, static_cast<int>(std::ceil((w.end_s - w.begin_s) * kFitCheckRateHz)));
  for (int k = 0; k <= n; ++k) {
    const double t = std::min(w.end_s, w.begin_s + k / kFitCheckRateHz);
    const double e = (decoded(t) - path.Evaluate(t)).norm();
    if (e > worst.value) worst = FitError{e, t};
  }
  return worst;
}

std::vector<Poly4dPiece> FitToPoly4d(const FittedPath& fit) {
  std::vector<Poly4dPiece> pieces;
  for (const BezierSegment& seg : fit.segments) {
    Poly4dPiece piece;
    const double T = seg.duration_ms / 1000.0;
    piece.duration_s = static_cast<float>(T);
    for (std::size_t axis = 0; axis < 3; ++axis) {
      std::array<double, 8> c;
      for (std::size_t i = 0; i < 8; ++i) c[i] = seg.control[i][static_cast<Eigen::Index>(axis)];
      const auto power = BezierToPower(c, T);
      for (std::size_t i = 0; i < 8; ++i)
        piece.coefficients[axis][i] = static_cast<float>(power[i]);
    }
    pieces.push_back(piece);
  }
  if (pieces.empty()) {
    Poly4dPiece hold;
    for (std::size_t axis = 0; axis < 3; ++axis) {
      hold.coefficients[axis][0] = static_cast<float>(fit.start_m[static_cast<Eigen::Index>(axis)]);
    }
    hold.duration_s = 0.001f;
    pieces.push_back(hold);
  }
  return pieces;
}

std::optional<std::int16_t> Millimetres(double v) {
  const double mm = std::round(v * 1000.0);
  if (!(std::abs(mm) <= 32767.0)) return std::nullopt;
  return static_cast<std::int16_t>(mm);
}

// nullopt when a coordinate is outside the format's +-32.767 m.
std::optional<CompressedTrajectory> FitToCompressed(const FittedPath& fit) {
  CompressedTrajectory out;
  std::array<std::int16_t, 3> previous{};
  for (std::size_t axis = 0; axis < 3; ++axis) {
    auto mm = Millimetres(fit.start_m[static_cast<Eigen::Index>(axis)]);
    if (!mm) return std::nullopt;
    out.start[axis] = *mm;
    previous[axis] = *mm;
  }
  for (const BezierSegment& seg : fit.segments) {
    CompressedSegment c;
    c.duration_ms = seg.duration_ms;
    for (std::size_t axis = 0; axis < 3; ++axis) {
      std::vector<std::int16_t> points;
      bool constant = true;
      for (std::size_t i = 1; i < 8; ++i) {
        auto mm = Millimetres(seg.control[i][static_cast<Eigen::Index>(axis)]);
        if (!mm) return std::nullopt;
        points.push_back(*mm);
        constant = constant && *mm == previous[axis];
      }
      if (!constant) c.points[axis] = std::move(points);
      if (!c.points[axis].empty()) previous[axis] = c.points[axis].back();
    }
    out.segments.push_back(std::move(c));
  }
  return out;
}

// Everything computed once per drone and shared by the formats.
struct DroneWork {
  Window window;
  FittedPath fit;
  std::vector<Poly4dPiece> poly4d;
  std::optional<CompressedTrajectory> compressed;
  std::size_t compressed_bytes = 0;
  std::vector<LightKey> keys;
  std::vector<std::uint8_t> light_program;
  std::optional<Error> error;
};

double RoundTo(double v, double step) { return std::round(v / step) * step; }

nlohmann::json Vec3Json(const Eigen::Vector3d& p, double step) {
  return nlohmann::json::array({RoundTo(p.x(), step), RoundTo(p.y(), step), RoundTo(p.z(), step)});
}

std::string Poly4dCsv(std::span<const Poly4dPiece> pieces) {
  std::string out = "duration";
  for (const char* axis : {"x", "y", "z", "yaw"}) {
    for (int k = 0; k < 8; ++k) out += std::string(",") + axis + "^" + std::to_string(k);
  }
  out += "\n";
  for (const Poly4dPiece& piece : pieces) {
    out += Float9(piece.duration_s);
    for (const auto& axis : piece.coefficients) {
      for (float c : axis) out += "," + Float9(c);
    }
    out += "\n";
  }
  return out;
}

std::string RadioUri(int k, const ExportParams& params) {
  char buffer[96];
  const int dongle = k / params.drones_per_radio;
  if (k < 256) {
    std::snprintf(buffer, sizeof(buffer), "radio://%d/%d/2M/E7E7E7E7%02X", dongle,
                  params.radio_channel, k);
  } else {
    std::snprintf(buffer, sizeof(buffer), "radio://%d/%d/2M/E7E7E7%04X", dongle,
                  params.radio_channel, k);
  }
  return buffer;
}

std::string JoinDrones(const std::vector<std::string>& items, std::size_t total) {
  std::string out;
  for (std::size_t i = 0; i < items.size(); ++i) out += (i ? "; " : "") + items[i];
  if (total > items.size()) out += "; and " + std::to_string(total - items.size()) + " more";
  return out;
}

Error Infeasible(const std::string& message) { return Error{ErrorCode::kInfeasible, message}; }

std::string CertificateFailureText(const SafetyCertificate& c) {
  std::string out;
  const auto extreme = [&](const char* name, const Extreme& e) {
    std::string s = std::string(name) + " " + Fixed(e.value, 4);
    if (e.drone >= 0) s += " (" + DroneName(e.drone);
    if (e.other_drone >= 0) s += " and " + DroneName(e.other_drone);
    if (e.drone >= 0) s += " at t = " + Fixed(e.time_s, 2) + " s)";
    return s;
  };
  out += extreme("min envelope distance", c.min_envelope_distance) + ", " +
         extreme("max speed m/s", c.max_speed_mps) + ", " +
         extreme("max acceleration m/s^2", c.max_accel_mps2) + ", " +
         extreme("min geofence margin m", c.min_geofence_margin_m);
  for (const Diagnostic& d : c.diagnostics) {
    if (d.severity == Severity::kError) out += "; " + d.ToString();
  }
  return out;
}

// What float32 storage can move the end of a piece evaluated at tau: every coefficient c_k and
// the duration are rounded to 2^-24 relative, so the value moves by at most
// u * sum_k |c_k| tau^k (1 + k) (the k from the rounded duration, d(c_k tau^k)/dtau * tau).
double Float32EndBoundM(const PiecewisePolynomial& path, int piece, double tau) {
  constexpr double kUnitRoundoff = 0x1p-24;
  double bound = 0.0;
  for (int a = 0; a < 3; ++a) {
    double power = 1.0;
    for (int k = 0; k <= path.Degree(); ++k) {
      bound += std::abs(path.Coefficient(piece, a, k)) * power * (1.0 + k);
      power *= tau;
    }
  }
  return kUnitRoundoff * bound;
}

// Float32 arithmetic makes a decoded trajectory jump where pieces meet (the firmware flies
// exactly that). A jump within `allowed_jump_m` (negative: what float32 storage of the two
// pieces' coefficients can explain, Float32EndBoundM times kRoundingSafety, at least
// kFloatNoiseM) is closed for the verifier by adding to each piece the straight line that moves
// both its ends to the knots' midpoints (so the change is at most half a jump, and nothing
// accumulates); a larger jump is a real fault of the encoder.
Expected<PiecewisePolynomial> CloseFloatJumps(const PiecewisePolynomial& path, int drone,
                                              double allowed_jump_m) {
  constexpr double kRoundingSafety = 4.0;
  const int m = path.PieceCount();
  const int n = path.Degree();
  if (m < 2 || n < 1) return path;
  const auto bp = path.Breakpoints();
  std::vector<double> coeffs(path.Coefficients().begin(), path.Coefficients().end());
  const auto at = [&](int piece, double tau) {
    Eigen::Vector3d p;
    for (int a = 0; a < 3; ++a) {
      double v = 0.0;
      for (int k = n; k >= 0; --k) v = v * tau + path.Coefficient(piece, a, k);
      p[a] = v;
    }
    return p;
  };
  std::vector<Eigen::Vector3d> knot(static_cast<std::size_t>(m) + 1);
  knot[0] = at(0, 0.0);
  knot[static_cast<std::size_t>(m)] =
      at(m - 1, bp[static_cast<std::size_t>(m)] - bp[static_cast<std::size_t>(m) - 1]);
  for (int i = 1; i < m; ++i) {
    const Eigen::Vector3d left =
        at(i - 1, bp[static_cast<std::size_t>(i)] - bp[static_cast<std::size_t>(i) - 1]);
    const Eigen::Vector3d right = at(i, 0.0);
    const double allowed =
        allowed_jump_m >= 0.0
            ? allowed_jump_m
            : std::max(
                  kFloatNoiseM,
                  kRoundingSafety * (Float32EndBoundM(path, i - 1,
                                                      bp[static_cast<std::size_t>(i)] -
                                                          bp[static_cast<std::size_t>(i) - 1]) +
                                     Float32EndBoundM(path, i, 0.0)));
    if ((left - right).norm() > allowed) {
      return MakeError(ErrorCode::kInfeasible,
                       DroneName(drone) + "'s decoded trajectory jumps by " +
                           Fixed((left - right).norm(), 6) +
                           " m at t = " + Fixed(bp[static_cast<std::size_t>(i)], 3) +
                           " s, more than float32 arithmetic explains (" + Fixed(allowed, 6) +
                           " m): the encoder wrote pieces that do not meet");
    }
    knot[static_cast<std::size_t>(i)] = 0.5 * (left + right);
  }
  for (int i = 0; i < m; ++i) {
    const double T = bp[static_cast<std::size_t>(i) + 1] - bp[static_cast<std::size_t>(i)];
    const Eigen::Vector3d ds = knot[static_cast<std::size_t>(i)] - at(i, 0.0);
    const Eigen::Vector3d de = knot[static_cast<std::size_t>(i) + 1] - at(i, T);
    for (int a = 0; a < 3; ++a) {
      const std::size_t c0 = (static_cast<std::size_t>(i) * 3 + static_cast<std::size_t>(a)) *
                             static_cast<std::size_t>(n + 1);
      coeffs[c0] += ds[a];
      coeffs[c0 + 1] += (de[a] - ds[a]) / T;
    }
  }
  return PiecewisePolynomial(n, std::vector<double>(bp.begin(), bp.end()), std::move(coeffs));
}

// The decoded show: `safe.show` with paths replaced.
Show DecodedShow(const Show& show, std::vector<PiecewisePolynomial> paths) {
  Show decoded = show;
  for (std::size_t k = 0; k < paths.size(); ++k) decoded.drones[k].path = std::move(paths[k]);
  return decoded;
}

struct SampleSet {
  std::vector<Eigen::Matrix3Xd> positions;
  double t0_s = 0.0;
  double dt_s = 0.0;
};

struct Verified {
  SafetyCertificate certificate;
  FitError fit;
  int fit_drone = -1;
};

// Checks the per-drone fit errors against the bound, then runs the verifier.
// `jump_allowance_m`: per drone, the jump CloseFloatJumps accepts where pieces meet (empty or
// negative: the float32 coefficient bound).
Expected<Verified> Verify(ExportFormat format, const Show& show,
                          std::vector<PiecewisePolynomial> paths, const std::vector<FitError>& fits,
                          const std::vector<double>& jump_allowance_m, const ExportParams& params,
                          const Verifier& verify, const SampleSet* samples,
                          const Progress& progress) {
  Verified v;
  std::vector<std::string> over;
  std::size_t over_count = 0;
  for (std::size_t k = 0; k < fits.size(); ++k) {
    if (fits[k].value > v.fit.value || v.fit_drone < 0) {
      v.fit = fits[k];
      v.fit_drone = static_cast<int>(k);
    }
    if (fits[k].value > params.max_fit_error_m) {
      ++over_count;
      if (over.size() < static_cast<std::size_t>(kMaxNamedDrones)) {
        over.push_back(DroneName(static_cast<int>(k)) + " is " + Fixed(fits[k].value, 4) +
                       " m off at t = " + Fixed(fits[k].time_s, 2) + " s");
      }
    }
  }
  const std::string name(ExportFormatName(format));
  if (over_count > 0) {
    return tl::unexpected(Infeasible(
        name + " export not written: the decoded trajectories exceed the fit error bound of " +
        Fixed(params.max_fit_error_m, 4) + " m: " + JoinDrones(over, over_count) +
        "; loosen export.max_fit_error_m (--max-fit-error-m)"));
  }
  for (std::size_t k = 0; k < paths.size(); ++k) {
    auto closed = CloseFloatJumps(paths[k], static_cast<int>(k),
                                  k < jump_allowance_m.size() ? jump_allowance_m[k] : -1.0);
    if (!closed) {
      return tl::unexpected(closed.error().WithContext(name + " export not written"));
    }
    paths[k] = std::move(*closed);
  }
  const Show decoded = DecodedShow(show, std::move(paths));
  auto certificate =
      samples != nullptr && verify.samples
          ? verify.samples(decoded, samples->positions, samples->t0_s, samples->dt_s, progress)
          : verify.show(decoded, progress);
  if (!certificate) {
    return tl::unexpected(certificate.error().WithContext(name + " export: verifying"));
  }
  if (!certificate->passed) {
    return tl::unexpected(Infeasible(name +
                                     " export not written: the decoded trajectories fail the "
                                     "safety certificate: " +
                                     CertificateFailureText(*certificate)));
  }
  v.certificate = std::move(*certificate);
  return v;
}

std::string CertificateText(const SafetyCertificate& certificate) {
  nlohmann::json j = certificate;
  return j.dump(2) + "\n";
}

std::size_t BytesUnder(const std::vector<ExportFile>& files, const std::string& prefix) {
  std::size_t total = 0;
  for (const ExportFile& f : files) {
    if (f.path.rfind(prefix, 0) == 0) total += f.bytes.size();
  }
  return total;
}

// Calls `row` with the numbers of every data line of a CSV text: the first line is the header
// (it must equal `header` unless that is empty), blank lines are skipped, and every other line
// holds exactly N finite numbers of magnitude <= max_abs separated by commas. `what` names the
// format in errors, which give the line and column; `row` may fail to stop the reading.
template <typename T, std::size_t N, typename Row>
Expected<void> ForEachCsvRow(std::string_view text, const std::string& what,
                             std::string_view header, T max_abs, Row&& row) {
  return ForEachLine(text, [&](int line_number, std::string_view line) -> Expected<void> {
    if (line_number == 1) {
      if (!header.empty() && line != header) {
        return MakeError(ErrorCode::kCorruptData,
                         what + ": expected the header " + std::string(header));
      }
      return {};
    }
    if (line.empty()) return {};
    const std::string at_line = what + " line " + std::to_string(line_number);
    std::array<T, N> values{};
    std::size_t at = 0;
    for (std::size_t i = 0; i < N; ++i) {
      const auto r = std::from_chars(line.data() + at, line.data() + line.size(), values[i]);
      if (r.ec != std::errc() || !std::isfinite(values[i]) || std::abs(values[i]) > max_abs) {
        return MakeError(ErrorCode::kCorruptData,
                         at_line + " column " + std::to_string(i + 1) + " is not a number");
      }
      at = static_cast<std::size_t>(r.ptr - line.data());
      if (i + 1 < N) {
        if (at >= line.size() || line[at] != ',') {
          return MakeError(ErrorCode::kCorruptData,
                           at_line + " has fewer than " + std::to_string(N) + " columns");
        }
        ++at;
      }
    }
    if (at != line.size()) {
      return MakeError(ErrorCode::kCorruptData,
                       at_line + " has more than " + std::to_string(N) + " columns");
    }
    return row(line_number, values);
  });
}

}  // namespace

std::string_view ExportFormatName(ExportFormat format) {
  switch (format) {
    case ExportFormat::kCrazyflie:
      return "crazyflie";
    case ExportFormat::kCrazyswarm2:
      return "crazyswarm2";
    case ExportFormat::kSkyc:
      return "skyc";
    case ExportFormat::kCsv:
      return "csv";
  }
  return "crazyflie";
}

std::optional<ExportFormat> ParseExportFormat(std::string_view name) {
  for (ExportFormat f : kAllExportFormats) {
    if (ExportFormatName(f) == name) return f;
  }
  return std::nullopt;
}

Expected<void> ExportParams::Validate() const {
  if (!(max_fit_error_m > kQuantisationMarginM)) {
    return MakeError(ErrorCode::kInvalidParams,
                     "max_fit_error_m = " + std::to_string(max_fit_error_m) +
                         " m leaves no room for the compressed format's millimetre quantisation; "
                         "use at least 0.002 m");
  }
  return {};
}

const ParamTable<ExportParams>& ExportParamTable() {
  static const auto table =
      ParamTable<ExportParams>("export")
          .Double("max_fit_error_m", &ExportParams::max_fit_error_m, "m", 0.002, 1.0,
                  "Largest distance between an exported trajectory and the safe path")
          .Int("led_tolerance_levels", &ExportParams::led_tolerance_levels, "levels", 1, 64,
               "Largest per-channel LED colour error of the exported light programmes")
          .Double("csv_rate_hz", &ExportParams::csv_rate_hz, "Hz", 1.0, 1000.0,
                  "Sample rate of the csv format")
          .Int("radio_channel", &ExportParams::radio_channel, "", 0, 125,
               "Crazyradio channel in the Crazyswarm2 URIs")
          .Int("drones_per_radio", &ExportParams::drones_per_radio, "drones", 1, 255,
               "Drones sharing one Crazyradio in the Crazyswarm2 URIs");
  return table;
}

nlohmann::json ExportResult::Summary() const {
  nlohmann::json j;
  j["format"] = "swan-export";
  j["version"] = 1;
  j["formats"] = nlohmann::json::array();
  for (const FormatSummary& f : formats) {
    nlohmann::json s;
    s["format"] = ExportFormatName(f.format);
    s["total_bytes"] = f.total_bytes;
    s["max_fit_error_m"] = f.max_fit_error_m;
    s["worst_fit_drone"] = f.worst_fit_drone;
    s["worst_fit_time_s"] = f.worst_fit_time_s;
    s["max_colour_error_levels"] = f.max_colour_error_levels;
    s["certificate_passed"] = f.certificate.passed;
    s["min_envelope_distance"] = f.certificate.min_envelope_distance.value;
    s["max_speed_mps"] = f.certificate.max_speed_mps.value;
    s["max_accel_mps2"] = f.certificate.max_accel_mps2.value;
    s["details"] = f.details;
    j["formats"].push_back(std::move(s));
  }
  return j;
}

Expected<PiecewisePolynomial> DecodeCrazyflieTrajectory(std::span<const std::uint8_t> bytes,
                                                        bool compressed, double start_time_s,
                                                        double show_end_s) {
  if (compressed) {
    auto traj = DecodeCompressed(bytes);
    if (!traj) return tl::unexpected(traj.error());
    const auto pieces = CompressedToPoly4d(*traj);
    return PathFromPieces(pieces, CompressedStartPoint(*traj).cast<double>(), start_time_s,
                          show_end_s);
  }
  auto pieces = DecodePoly4d(bytes);
  if (!pieces) return tl::unexpected(pieces.error());
  return PathFromPieces(*pieces, EvaluatePoly4d(*pieces, 0.0f).cast<double>(), start_time_s,
                        show_end_s);
}

Expected<PiecewisePolynomial> DecodeCrazyswarm2Csv(std::string_view text, double start_time_s,
                                                   double show_end_s) {
  std::vector<Poly4dPiece> pieces;
  auto read = ForEachCsvRow<float, 33>(
      text, "Crazyswarm2 CSV", "", std::numeric_limits<float>::max(),
      [&](int line_number, const std::array<float, 33>& values) -> Expected<void> {
        Poly4dPiece piece;
        piece.duration_s = values[0];
        if (!(piece.duration_s >= 0.0f) || piece.duration_s > 1e6f) {
          return MakeError(ErrorCode::kCorruptData, "Crazyswarm2 CSV line " +
                                                        std::to_string(line_number) +
                                                        " has a negative or huge duration");
        }
        for (std::size_t axis = 0; axis < 4; ++axis) {
          for (std::size_t k = 0; k < 8; ++k) {
            piece.coefficients[axis][k] = values[1 + axis * 8 + k];
          }
        }
        pieces.push_back(piece);
        return {};
      });
  if (!read) return tl::unexpected(read.error());
  if (pieces.empty()) return MakeError(ErrorCode::kCorruptData, "Crazyswarm2 CSV has no pieces");
  return PathFromPieces(pieces, EvaluatePoly4d(pieces, 0.0f).cast<double>(), start_time_s,
                        show_end_s);
}

Expected<CsvTrack> DecodeSampleCsv(std::string_view text) {
  std::vector<double> times;
  std::vector<double> coeffs;  // degree 1 pieces, built after reading
  std::vector<Eigen::Vector3d> points;
  CsvTrack track;
  auto read = ForEachCsvRow<double, 7>(
      text, "CSV", "t,x,y,z,r,g,b", 1e7,
      [&](int line_number, const std::array<double, 7>& v) -> Expected<void> {
        if (!times.empty() && !(v[0] > times.back())) {
          return MakeError(ErrorCode::kCorruptData,
                           "CSV line " + std::to_string(line_number) + ": times must increase");
        }
        for (std::size_t c = 4; c < 7; ++c) {
          if (v[c] < 0 || v[c] > 255 || v[c] != std::floor(v[c])) {
            return MakeError(ErrorCode::kCorruptData, "CSV line " + std::to_string(line_number) +
                                                          ": colours are integers in [0, 255]");
          }
        }
        times.push_back(v[0]);
        points.emplace_back(v[1], v[2], v[3]);
        track.leds.keyframes.push_back(
            LedKeyframe{v[0], Rgb{static_cast<std::uint8_t>(v[4]), static_cast<std::uint8_t>(v[5]),
                                  static_cast<std::uint8_t>(v[6])}});
        return {};
      });
  if (!read) return tl::unexpected(read.error());
  if (times.size() < 2) return MakeError(ErrorCode::kCorruptData, "CSV: fewer than two samples");
  for (std::size_t i = 0; i + 1 < times.size(); ++i) {
    const double dt = times[i + 1] - times[i];
    for (int axis = 0; axis < 3; ++axis) {
      coeffs.push_back(points[i][axis]);
      coeffs.push_back((points[i + 1][axis] - points[i][axis]) / dt);
    }
  }
  track.path = PiecewisePolynomial(1, std::move(times), std::move(coeffs));
  if (auto ok = track.path.Validate(); !ok) {
    return MakeError(ErrorCode::kCorruptData, "CSV: " + ok.error().message);
  }
  return track;
}

Expected<std::vector<SkycDrone>> DecodeSkyc(std::span<const std::uint8_t> bytes,
                                            double show_end_s) {
  auto entries = ReadZip(bytes);
  if (!entries) return tl::unexpected(entries.error());
  const ZipEntry* show_entry = nullptr;
  for (const ZipEntry& e : *entries) {
    if (e.name == "show.json") show_entry = &e;
  }
  if (show_entry == nullptr) return MakeError(ErrorCode::kCorruptData, ".skyc: no show.json entry");
  const nlohmann::json show = nlohmann::json::parse(show_entry->data, nullptr, false);
  if (show.is_discarded())
    return MakeError(ErrorCode::kCorruptData, ".skyc: show.json is not JSON");
  const auto corrupt = [](const std::string& what) {
    return MakeError(ErrorCode::kCorruptData, ".skyc show.json: " + what);
  };
  try {
    if (!show.is_object() || show.value("version", 0) != 1) return corrupt("version must be 1");
    const nlohmann::json& drones = show.at("swarm").at("drones");
    if (!drones.is_array()) return corrupt("swarm.drones is not an array");
    std::vector<SkycDrone> out;
    for (std::size_t k = 0; k < drones.size(); ++k) {
      const nlohmann::json& settings = drones[k].at("settings");
      const nlohmann::json& traj = settings.at("trajectory");
      if (traj.contains("$ref")) return corrupt("$ref trajectories are not supported");
      if (traj.at("version").get<int>() != 1) return corrupt("trajectory version must be 1");
      const double takeoff = traj.value("takeoffTime", 0.0);
      const nlohmann::json& points = traj.at("points");
      if (!points.is_array() || points.empty()) return corrupt("a trajectory has no points");
      const auto vec = [&](const nlohmann::json& a) -> Expected<Eigen::Vector3d> {
        if (!a.is_array() || a.size() != 3) return corrupt("a point is not [x, y, z]");
        Eigen::Vector3d p(a[0].get<double>(), a[1].get<double>(), a[2].get<double>());
        if (!p.allFinite()) return corrupt("a point is not finite");
        return p;
      };
      constexpr int kDeg = 7;
      std::vector<double> breaks;
      std::vector<double> coeffs;
      const auto add_constant = [&](const Eigen::Vector3d& p) {
        for (int axis = 0; axis < 3; ++axis) {
          coeffs.push_back(p[axis]);
          for (int i = 1; i <= kDeg; ++i) coeffs.push_back(0.0);
        }
      };
      if (!points[0].is_array() || points[0].size() < 2) return corrupt("a malformed first point");
      const double t0 = takeoff + points[0][0].get<double>();
      auto p0 = vec(points[0][1]);
      if (!p0) return tl::unexpected(p0.error());
      if (!std::isfinite(t0)) return corrupt("a non-finite time");
      const double lo = std::min(0.0, t0);
      breaks.push_back(lo);
      if (t0 > lo) {
        add_constant(*p0);
        breaks.push_back(t0);
      }
      Eigen::Vector3d previous = *p0;
      double t_prev = t0;
      for (std::size_t i = 1; i < points.size(); ++i) {
        const nlohmann::json& pt = points[i];
        if (!pt.is_array() || pt.size() < 2) return corrupt("a malformed point");
        const double t = takeoff + pt[0].get<double>();
        if (!std::isfinite(t) || !(t > t_prev)) return corrupt("point times must increase");
        auto end = vec(pt[1]);
        if (!end) return tl::unexpected(end.error());
        std::vector<Eigen::Vector3d> control = {previous};
        if (pt.size() > 2) {
          if (!pt[2].is_array() || pt[2].size() > 6) {
            return corrupt("more than 6 control points (Bezier degree above 7)");
          }
          for (const auto& c : pt[2]) {
            auto q = vec(c);
            if (!q) return tl::unexpected(q.error());
            control.push_back(*q);
          }
        }
        control.push_back(*end);
        const int n = static_cast<int>(control.size()) - 1;
        const double T = t - t_prev;
        for (int axis = 0; axis < 3; ++axis) {
          std::array<double, 8> power{};
          double t_power = 1.0;
          for (int j = 0; j <= n; ++j) {
            double sum = 0.0;
            for (int m = 0; m <= j; ++m) {
              double bin_jm = 1.0;
              for (int q = 1; q <= m; ++q) bin_jm = bin_jm * (j - m + q) / q;
              sum += (((j - m) % 2 == 0) ? 1.0 : -1.0) * bin_jm *
                     control[static_cast<std::size_t>(m)][axis];
            }
            double bin_nj = 1.0;
            for (int q = 1; q <= j; ++q) bin_nj = bin_nj * (n - j + q) / q;
            power[static_cast<std::size_t>(j)] = bin_nj * sum / t_power;
            t_power *= T;
          }
          coeffs.insert(coeffs.end(), power.begin(), power.end());
        }
        breaks.push_back(t);
        previous = *end;
        t_prev = t;
      }
      const double hi = std::max(show_end_s, t_prev + 1e-3);
      add_constant(previous);
      breaks.push_back(hi);
      SkycDrone drone;
      drone.path = PiecewisePolynomial(kDeg, std::move(breaks), std::move(coeffs));
      if (auto ok = drone.path.Validate(); !ok) return corrupt(ok.error().message);
      if (settings.contains("home")) {
        auto home = vec(settings.at("home"));
        if (!home) return tl::unexpected(home.error());
        drone.home_m = *home;
      } else {
        drone.home_m = *p0;
      }
      if (settings.contains("lights")) {
        const nlohmann::json& lights = settings.at("lights");
        if (lights.at("version").get<int>() != 1) return corrupt("lights version must be 1");
        auto program = Base64Decode(lights.at("data").get<std::string>());
        if (!program) return tl::unexpected(program.error());
        auto leds = DecodeLightProgram(*program);
        if (!leds) return tl::unexpected(leds.error());
        drone.leds = std::move(*leds);
      }
      out.push_back(std::move(drone));
    }
    return out;
  } catch (const nlohmann::json::exception& e) {
    return corrupt(std::string("a missing or mistyped field (") + e.what() + ")");
  }
}

Expected<ExportResult> ExportShow(const SafeShow& safe, std::span<const ExportFormat> formats,
                                  const ExportParams& params, const Verifier& verify,
                                  const Progress& progress) {
  if (auto ok = params.Validate(); !ok) return tl::unexpected(ok.error().WithContext("export"));
  if (auto ok = safe.Validate(); !ok) return tl::unexpected(ok.error());
  const Show& show = safe.show;
  const int n = show.DroneCount();
  const double show_end = show.duration_s;
  const auto want = [&](ExportFormat f) {
    return std::find(formats.begin(), formats.end(), f) != formats.end();
  };
  const bool need_fit = want(ExportFormat::kCrazyflie) || want(ExportFormat::kCrazyswarm2) ||
                        want(ExportFormat::kSkyc);
  const bool need_lights = want(ExportFormat::kCrazyflie) || want(ExportFormat::kSkyc);

  // 1. Per drone: flight window, fit, encodings, LED keys.
  std::vector<DroneWork> work(static_cast<std::size_t>(n));
  FitOptions fit_options;
  fit_options.tolerance_m = params.max_fit_error_m - kQuantisationMarginM;
  if (const auto preset = FindVehiclePreset(show.vehicle_preset)) {
    fit_options.floor_z_m = preset->flight_volume_m.min().z();
  }
  tbb::parallel_for(0, n, [&](int k) {
    if (progress.IsCancelled()) return;
    DroneWork& w = work[static_cast<std::size_t>(k)];
    const DroneTrack& drone = show.drones[static_cast<std::size_t>(k)];
    w.window = FlightWindow(drone);
    if (need_fit) {
      auto fit = FitSepticBezier(drone.path, w.window.begin_s, w.window.end_s, fit_options);
      if (!fit) {
        w.error = fit.error().WithContext(DroneName(k));
        return;
      }
      w.fit = std::move(*fit);
      w.poly4d = FitToPoly4d(w.fit);
      w.compressed = FitToCompressed(w.fit);
      if (w.compressed) w.compressed_bytes = CompressedSize(*w.compressed);
    }
    if (need_lights) {
      w.keys = SimplifyLedTrack(drone.leds, show_end, params.led_tolerance_levels);
      w.light_program = EncodeLightProgram(w.keys);
    }
  });
  if (progress.IsCancelled()) return MakeError(ErrorCode::kCancelled, "export cancelled");
  for (const DroneWork& w : work) {
    if (w.error) return tl::unexpected(*w.error);
  }
  progress.Report(0.4, "fitted");

  ExportResult result;
  const std::size_t format_count = std::max<std::size_t>(1, formats.size());
  std::size_t format_index = 0;
  for (ExportFormat format : kAllExportFormats) {
    if (!want(format)) continue;
    const Progress sub = progress.Sub(0.4 + 0.6 * format_index / format_count,
                                      0.4 + 0.6 * (format_index + 1) / format_count);
    ++format_index;
    if (progress.IsCancelled()) return MakeError(ErrorCode::kCancelled, "export cancelled");
    const std::string dir = std::string(ExportFormatName(format)) + "/";
    std::vector<ExportFile> files;
    std::vector<PiecewisePolynomial> decoded(static_cast<std::size_t>(n));
    std::vector<FitError> fits(static_cast<std::size_t>(n));
    std::vector<double> jump_allowance(static_cast<std::size_t>(n), -1.0);
    std::vector<int> colour_errors(static_cast<std::size_t>(n), 0);
    std::vector<std::optional<Error>> errors(static_cast<std::size_t>(n));
    FormatSummary summary;
    summary.format = format;
    SampleSet sample_set;

    if (format == ExportFormat::kCrazyflie) {
      // Choose the encoding per drone; fail naming every drone that fits neither.
      std::vector<std::string> too_big;
      std::size_t too_big_count = 0;
      std::vector<bool> use_poly(static_cast<std::size_t>(n));
      for (int k = 0; k < n; ++k) {
        const DroneWork& w = work[static_cast<std::size_t>(k)];
        const int pieces = static_cast<int>(w.poly4d.size());
        use_poly[static_cast<std::size_t>(k)] = pieces <= kMaxPoly4dPieces;
        const bool compressed_fits =
            w.compressed && w.compressed_bytes <= kTrajectoryMemoryBytes - kCrcPrefixBytes;
        if (!use_poly[static_cast<std::size_t>(k)] && !compressed_fits) {
          ++too_big_count;
          if (too_big.size() < static_cast<std::size_t>(kMaxNamedDrones)) {
            too_big.push_back(DroneName(k) + " needs " + std::to_string(pieces) + " pieces over " +
                              Fixed(w.window.end_s - w.window.begin_s, 1) +
                              " s from t = " + Fixed(w.window.begin_s, 1) + " s (" +
                              (w.compressed
                                   ? std::to_string(w.compressed_bytes) + " bytes compressed"
                                   : std::string("outside the compressed format's +-32.767 m")) +
                              ")");
          }
        }
        if (w.light_program.size() > kMaxLightProgramBytes) {
          return tl::unexpected(
              Infeasible("crazyflie export not written: " + DroneName(k) +
                         "'s light programme takes " + std::to_string(w.light_program.size()) +
                         " bytes, more than the " + std::to_string(kMaxLightProgramBytes) +
                         " bytes of light-program memory; raise export.led_tolerance_levels"));
        }
      }
      if (too_big_count > 0) {
        return tl::unexpected(Infeasible(
            "crazyflie export not written: " + std::to_string(too_big_count) +
            " drone(s) fit neither the raw poly4d format (at most 31 pieces) nor the compressed "
            "format (at most 4092 bytes) of the 4096-byte trajectory memory within " +
            Fixed(params.max_fit_error_m, 4) + " m: " + JoinDrones(too_big, too_big_count) +
            ". Shorten the show (or split it into several uploads), slow its motion, or loosen "
            "export.max_fit_error_m (--max-fit-error-m)"));
      }
      std::vector<std::array<ExportFile, 3>> drone_files(static_cast<std::size_t>(n));
      tbb::parallel_for(0, n, [&](int k) {
        const std::size_t i = static_cast<std::size_t>(k);
        const DroneWork& w = work[i];
        const DroneTrack& drone = show.drones[i];
        std::vector<std::uint8_t> bytes;
        if (use_poly[i]) {
          bytes = EncodePoly4d(w.poly4d);
        } else {
          auto encoded = EncodeCompressed(*w.compressed);
          if (!encoded) {
            errors[i] = encoded.error().WithContext(DroneName(k));
            return;
          }
          bytes = std::move(*encoded);
        }
        // Decode what was written, as the firmware will.
        std::vector<Poly4dPiece> pieces;
        Eigen::Vector3f start;
        if (use_poly[i]) {
          auto back = DecodePoly4d(bytes);
          if (!back) {
            errors[i] = back.error();
            return;
          }
          pieces = std::move(*back);
          start = EvaluatePoly4d(pieces, 0.0f);
        } else {
          auto back = DecodeCompressed(bytes);
          if (!back) {
            errors[i] = back.error();
            return;
          }
          pieces = CompressedToPoly4d(*back);
          start = CompressedStartPoint(*back);
          // Compressed pieces share their end control point, so their exact curves meet; the
          // jump is the firmware's float32 Bezier-to-polynomial conversion (up to 1 mm tens of
          // metres from the origin), which is what it flies and what the fit error measures.
          jump_allowance[i] = params.max_fit_error_m;
        }
        const double begin = w.window.begin_s;
        fits[i] = MeasureFitError(drone.path, w.window, [&](double t) -> Eigen::Vector3d {
          if (pieces.empty()) return start.cast<double>();
          return EvaluatePoly4d(pieces, static_cast<float>(t - begin)).cast<double>();
        });
        decoded[i] = PathFromPieces(pieces, start.cast<double>(), begin, show_end);
        auto lights = DecodeLightProgram(w.light_program);
        const std::string stock = EncodeStockLedSchedule(w.keys);
        auto stock_back = DecodeStockLedSchedule(stock);
        if (!lights || !stock_back) {
          errors[i] = lights ? stock_back.error() : lights.error();
          return;
        }
        colour_errors[i] = std::max(MaxColourError(*lights, drone.leds, show_end).levels,
                                    MaxColourError(*stock_back, drone.leds, show_end).levels);
        const std::string base = dir + DroneName(k) + "/";
        drone_files[i][0] =
            ExportFile{base + "trajectory.bin", std::string(bytes.begin(), bytes.end())};
        drone_files[i][1] = ExportFile{base + "lights.bin",
                                       std::string(w.light_program.begin(), w.light_program.end())};
        drone_files[i][2] = ExportFile{base + "leds.csv", stock};
      });
      for (const auto& e : errors) {
        if (e) return tl::unexpected(*e);
      }
      nlohmann::json manifest;
      manifest["format"] = "swan-crazyflie-export";
      manifest["version"] = 1;
      manifest["show_duration_s"] = show_end;
      manifest["trajectory_memory_bytes"] = kTrajectoryMemoryBytes;
      manifest["drones"] = nlohmann::json::array();
      int poly_count = 0;
      std::size_t max_traj = 0;
      std::size_t max_light = 0;
      int max_pieces = 0;
      for (int k = 0; k < n; ++k) {
        const std::size_t i = static_cast<std::size_t>(k);
        const DroneWork& w = work[i];
        poly_count += use_poly[i] ? 1 : 0;
        max_traj = std::max(max_traj, drone_files[i][0].bytes.size());
        max_light = std::max(max_light, w.light_program.size());
        max_pieces = std::max(max_pieces, static_cast<int>(w.poly4d.size()));
        nlohmann::json d;
        d["name"] = DroneName(k);
        d["trajectory"] = drone_files[i][0].path.substr(dir.size());
        d["encoding"] = use_poly[i] ? "poly4d" : "compressed";
        d["define_trajectory_type"] = use_poly[i] ? 0 : 1;
        d["pieces"] = w.poly4d.size();
        d["trajectory_bytes"] = drone_files[i][0].bytes.size();
        d["start_time_s"] = w.window.begin_s;
        d["duration_s"] = w.window.end_s - w.window.begin_s;
        d["flies"] = w.window.flies;
        d["home_m"] = Vec3Json(show.drones[i].pad_m, 1e-6);
        d["light_program"] = drone_files[i][1].path.substr(dir.size());
        d["light_program_bytes"] = w.light_program.size();
        d["stock_led_schedule"] = drone_files[i][2].path.substr(dir.size());
        d["fit_error_m"] = fits[i].value;
        manifest["drones"].push_back(std::move(d));
        for (auto& f : drone_files[i]) files.push_back(std::move(f));
      }
      files.push_back(ExportFile{dir + "manifest.json", manifest.dump(1) + "\n"});
      summary.details = {{"poly4d_drones", poly_count},
                         {"compressed_drones", n - poly_count},
                         {"max_pieces", max_pieces},
                         {"max_trajectory_bytes", max_traj},
                         {"max_light_program_bytes", max_light}};
    } else if (format == ExportFormat::kCrazyswarm2) {
      std::vector<std::string> csv(static_cast<std::size_t>(n));
      tbb::parallel_for(0, n, [&](int k) {
        const std::size_t i = static_cast<std::size_t>(k);
        const DroneWork& w = work[i];
        csv[i] = Poly4dCsv(w.poly4d);
        auto back = DecodeCrazyswarm2Csv(csv[i], w.window.begin_s, show_end);
        if (!back) {
          errors[i] = back.error().WithContext(DroneName(k));
          return;
        }
        fits[i] = MeasureFitError(show.drones[i].path, w.window,
                                  [&](double t) { return back->Evaluate(t); });
        decoded[i] = std::move(*back);
      });
      for (const auto& e : errors) {
        if (e) return tl::unexpected(*e);
      }
      std::string yaml = "fileversion: 3\nrobots:\n";
      nlohmann::json manifest;
      manifest["format"] = "swan-crazyswarm2-export";
      manifest["version"] = 1;
      manifest["drones"] = nlohmann::json::array();
      int over_31 = 0;
      for (int k = 0; k < n; ++k) {
        const std::size_t i = static_cast<std::size_t>(k);
        const Eigen::Vector3d start = work[i].fit.start_m;
        yaml += "  cf" + std::to_string(k) +
                ":\n    enabled: true\n    uri: " + RadioUri(k, params) +
                "\n    initial_position: [" + Fixed(RoundTo(start.x(), 1e-4) + 0.0, 4) + ", " +
                Fixed(RoundTo(start.y(), 1e-4) + 0.0, 4) + ", " +
                Fixed(RoundTo(start.z(), 1e-4) + 0.0, 4) + "]\n    type: cf21\n";
        over_31 += work[i].poly4d.size() > static_cast<std::size_t>(kMaxPoly4dPieces) ? 1 : 0;
        files.push_back(ExportFile{dir + DroneName(k) + ".csv", std::move(csv[i])});
        manifest["drones"].push_back({{"name", "cf" + std::to_string(k)},
                                      {"trajectory", DroneName(k) + ".csv"},
                                      {"pieces", work[i].poly4d.size()},
                                      {"start_time_s", work[i].window.begin_s},
                                      {"flies", work[i].window.flies},
                                      {"fit_error_m", fits[i].value}});
      }
      yaml +=
          "robot_types:\n  cf21:\n    motion_capture:\n      tracking: librigidbodytracker\n"
          "    big_quad: false\n    battery:\n      voltage_warning: 3.8\n"
          "      voltage_critical: 3.7\nall:\n  firmware_params:\n    commander:\n"
          "      enHighLevel: 1\n    stabilizer:\n      estimator: 2\n      controller: 2\n"
          "  reference_frame: world\n  broadcasts:\n    num_repeats: 15\n"
          "    delay_between_repeats_ms: 1\n";
      files.push_back(ExportFile{dir + "crazyflies.yaml", yaml});
      files.push_back(ExportFile{dir + "manifest.json", manifest.dump(1) + "\n"});
      summary.details = {{"drones_over_31_pieces", over_31}};
      if (over_31 > 0) {
        result.diagnostics.push_back(Diagnostic{
            Severity::kWarning, "export.crazyswarm2-pieces", std::nullopt, std::nullopt,
            std::to_string(over_31) +
                " Crazyswarm2 trajectories have more than 31 pieces: upload them in parts "
                "(Crazyswarm2's upload during flight) or use the crazyflie compressed format"});
      }
    } else if (format == ExportFormat::kSkyc) {
      nlohmann::json spec;
      spec["version"] = 1;
      const auto preset = FindVehiclePreset(show.vehicle_preset);
      const bool outdoor = preset && preset->name == "outdoor";
      spec["environment"] = {{"type", outdoor ? "outdoor" : "indoor"}};
      spec["meta"] = {{"title", "SWAN Studio show"}};
      if (preset) {
        spec["settings"]["validation"] = {{"maxAltitude", preset->flight_volume_m.max().z()},
                                          {"maxVelocityXY", preset->max_speed_mps},
                                          {"maxVelocityZ", preset->max_vertical_speed_mps},
                                          {"maxAcceleration", preset->max_accel_mps2},
                                          {"minDistance", preset->base_distance_m}};
      } else {
        result.diagnostics.push_back(
            Diagnostic{Severity::kWarning, "export.skyc-validation", std::nullopt, std::nullopt,
                       "the show's vehicle preset '" + show.vehicle_preset +
                           "' is unknown: the .skyc file has no validation settings"});
      }
      nlohmann::json drones = nlohmann::json::array();
      for (int k = 0; k < n; ++k) {
        const std::size_t i = static_cast<std::size_t>(k);
        const DroneWork& w = work[i];
        if (w.light_program.size() > 0xFFFF) {
          return tl::unexpected(Infeasible(
              "skyc export not written: " + DroneName(k) + "'s light programme takes " +
              std::to_string(w.light_program.size()) +
              " bytes (the player's limit is 65535); raise export.led_tolerance_levels"));
        }
        nlohmann::json points = nlohmann::json::array();
        points.push_back({0.0, Vec3Json(w.fit.start_m, kSkycResolutionM), nlohmann::json::array()});
        long t_ms = 0;
        for (const BezierSegment& seg : w.fit.segments) {
          t_ms += seg.duration_ms;
          nlohmann::json control = nlohmann::json::array();
          for (std::size_t c = 1; c < 7; ++c)
            control.push_back(Vec3Json(seg.control[c], kSkycResolutionM));
          points.push_back({t_ms / 1000.0, Vec3Json(seg.control[7], kSkycResolutionM), control});
        }
        nlohmann::json settings;
        settings["name"] = DroneName(k);
        settings["home"] = Vec3Json(show.drones[i].pad_m, kSkycResolutionM);
        settings["trajectory"] = {
            {"version", 1}, {"takeoffTime", w.window.begin_s}, {"points", std::move(points)}};
        settings["lights"] = {{"version", 1}, {"data", Base64Encode(w.light_program)}};
        drones.push_back({{"type", "generic"}, {"settings", std::move(settings)}});
      }
      spec["swarm"] = {{"drones", std::move(drones)}};
      auto zip = WriteZip({ZipEntry{"show.json", spec.dump()}});
      if (!zip) return tl::unexpected(zip.error());
      const std::span<const std::uint8_t> zip_bytes(
          reinterpret_cast<const std::uint8_t*>(zip->data()), zip->size());
      auto back = DecodeSkyc(zip_bytes, show_end);
      if (!back) return tl::unexpected(back.error().WithContext("skyc export: decoding"));
      if (static_cast<int>(back->size()) != n) {
        return MakeError(ErrorCode::kInternal, "skyc export: the decoded drone count differs");
      }
      tbb::parallel_for(0, n, [&](int k) {
        const std::size_t i = static_cast<std::size_t>(k);
        SkycDrone& d = (*back)[i];
        fits[i] = MeasureFitError(show.drones[i].path, work[i].window,
                                  [&](double t) { return d.path.Evaluate(t); });
        colour_errors[i] = MaxColourError(d.leds, show.drones[i].leds, show_end).levels;
        decoded[i] = std::move(d.path);
      });
      files.push_back(ExportFile{dir + "show.skyc", std::move(*zip)});
    } else {
      const double step = 1.0 / params.csv_rate_hz;
      // Uniform samples k * step over [0, show end] (the verifier takes a fixed step).
      const int sample_count = static_cast<int>(std::floor(show_end / step + 1e-9)) + 1;
      sample_set.t0_s = 0.0;
      sample_set.dt_s = step;
      sample_set.positions.assign(static_cast<std::size_t>(sample_count), Eigen::Matrix3Xd(3, n));
      std::vector<std::string> csv(static_cast<std::size_t>(n));
      tbb::parallel_for(0, n, [&](int k) {
        const std::size_t i = static_cast<std::size_t>(k);
        const DroneTrack& drone = show.drones[i];
        std::string text = "t,x,y,z,r,g,b\n";
        std::vector<double> times;
        for (int s = 0; s < sample_count; ++s) times.push_back(s * step);
        for (double t : times) {
          const Eigen::Vector3d p = drone.path.Evaluate(t);
          const Rgb c = drone.leds.ColourAt(t);
          text += Fixed(t, 4) + "," + Fixed(p.x(), 4) + "," + Fixed(p.y(), 4) + "," +
                  Fixed(p.z(), 4) + "," + std::to_string(c[0]) + "," + std::to_string(c[1]) + "," +
                  std::to_string(c[2]) + "\n";
        }
        auto back = DecodeSampleCsv(text);
        if (!back) {
          errors[i] = back.error().WithContext(DroneName(k));
          return;
        }
        // A sampled format: its error is measured at its samples.
        FitError worst;
        int colour = 0;
        for (double t : times) {
          const double e = (back->path.Evaluate(t) - drone.path.Evaluate(t)).norm();
          if (e > worst.value) worst = FitError{e, t};
          const Rgb a = back->leds.ColourAt(t);
          const Rgb b = drone.leds.ColourAt(t);
          for (std::size_t ch = 0; ch < 3; ++ch) colour = std::max(colour, std::abs(a[ch] - b[ch]));
        }
        fits[i] = worst;
        colour_errors[i] = colour;
        for (int s = 0; s < sample_count; ++s) {
          sample_set.positions[static_cast<std::size_t>(s)].col(k) =
              back->path.Evaluate(times[static_cast<std::size_t>(s)]);
        }
        decoded[i] = std::move(back->path);
        csv[i] = std::move(text);
      });
      for (const auto& e : errors) {
        if (e) return tl::unexpected(*e);
      }
      nlohmann::json manifest;
      manifest["format"] = "swan-csv-export";
      manifest["version"] = 1;
      manifest["rate_hz"] = params.csv_rate_hz;
      manifest["show_duration_s"] = show_end;
      manifest["columns"] = {"t_s", "x_m", "y_m", "z_m", "r", "g", "b"};
      manifest["drones"] = nlohmann::json::array();
      for (int k = 0; k < n; ++k) {
        const std::size_t i = static_cast<std::size_t>(k);
        manifest["drones"].push_back({{"name", DroneName(k)},
                                      {"file", DroneName(k) + ".csv"},
                                      {"home_m", Vec3Json(show.drones[i].pad_m, 1e-6)}});
        files.push_back(ExportFile{dir + DroneName(k) + ".csv", std::move(csv[i])});
      }
      files.push_back(ExportFile{dir + "manifest.json", manifest.dump(1) + "\n"});
    }

    int worst_colour = 0;
    int worst_colour_drone = -1;
    for (int k = 0; k < n; ++k) {
      if (colour_errors[static_cast<std::size_t>(k)] > worst_colour) {
        worst_colour = colour_errors[static_cast<std::size_t>(k)];
        worst_colour_drone = k;
      }
    }
    if (worst_colour > params.led_tolerance_levels + kColourRoundingLevels) {
      return tl::unexpected(
          Infeasible(std::string(ExportFormatName(format)) + " export not written: " +
                     DroneName(worst_colour_drone) + "'s decoded LED colours differ by " +
                     std::to_string(worst_colour) + " levels from its LED track (tolerance " +
                     std::to_string(params.led_tolerance_levels) + ")"));
    }
    auto verified = Verify(format, show, std::move(decoded), fits, jump_allowance, params, verify,
                           sample_set.positions.empty() ? nullptr : &sample_set, sub);
    if (!verified) return tl::unexpected(verified.error());
    summary.certificate = std::move(verified->certificate);
    summary.max_fit_error_m = verified->fit.value;
    summary.worst_fit_drone = verified->fit_drone;
    summary.worst_fit_time_s = verified->fit.time_s;
    summary.max_colour_error_levels = worst_colour;
    files.push_back(
        ExportFile{dir + "safety_certificate.json", CertificateText(summary.certificate)});
    for (auto& f : files) result.files.push_back(std::move(f));
    summary.total_bytes = BytesUnder(result.files, dir);
    result.formats.push_back(std::move(summary));
    sub.Report(1.0, std::string(ExportFormatName(format)));
  }
  return result;
}

Expected<void> WriteExport(const ExportResult& result, const std::filesystem::path& dir,
                           const Progress& progress) {
  for (std::size_t i = 0; i < result.files.size(); ++i) {
    if (progress.IsCancelled()) return MakeError(ErrorCode::kCancelled, "export cancelled");
    const ExportFile& file = result.files[i];
    if (auto ok = WriteFileAtomic(dir / file.path, file.bytes); !ok) return ok;
    if (i % 64 == 0) progress.Report(static_cast<double>(i) / result.files.size());
  }
  return WriteFileAtomic(dir / "export.json", result.Summary().dump(2) + "\n");
}

}  // namespace swan::export_
