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

// One decoded Crazyflie trajectory part: pieces in local time, started at start_time_s.
struct DecodedPart {
  double start_time_s = 0.0;
  std::vector<Poly4dPiece> pieces;
};

// Where a part's float32 durations may end off its successor's exact start (whole
// milliseconds summed in double): sums of up to a few hundred float32 durations, far below.
constexpr double kPartJoinSlackS = 1e-5;

// A degree-7 path over show time from parts of pieces in local time, as the firmware flies them:
// `start` before the first part, part k from its start until part k + 1 starts (its end point
// held if it ends earlier), the last part's end point held after it, covering
// [min(0, first start), show_end].
PiecewisePolynomial PathFromParts(std::span<const DecodedPart> parts, const Eigen::Vector3d& start,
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
  const double first = parts.empty() ? 0.0 : parts.front().start_time_s;
  const double lo = std::min(0.0, first);
  breaks.push_back(lo);
  if (first > lo) {
    add_constant(start);
    breaks.push_back(first);
  }
  double t = first;
  Eigen::Vector3d end = start;
  for (std::size_t p = 0; p < parts.size(); ++p) {
    const bool last_part = p + 1 == parts.size();
    const double next =
        last_part ? std::numeric_limits<double>::infinity() : parts[p + 1].start_time_s;
    t = std::max(t, parts[p].start_time_s);
    for (const Poly4dPiece& piece : parts[p].pieces) {
      if (!(piece.duration_s > 0.0f) || !(t < next)) continue;
      double piece_end = t + piece.duration_s;
      if (piece_end >= next - kPartJoinSlackS) piece_end = next;
      for (std::size_t axis = 0; axis < 3; ++axis) {
        for (float c : piece.coefficients[axis]) coeffs.push_back(c);
      }
      breaks.push_back(piece_end);
      end =
          EvaluatePoly4d(std::span<const Poly4dPiece>(&piece, 1), static_cast<float>(piece_end - t))
              .cast<double>();
      t = piece_end;
    }
    if (!last_part && t < next) {
      add_constant(end);
      breaks.push_back(next);
      t = next;
    }
  }
  const double hi = std::max(show_end_s, t + 1e-3);
  if (breaks.size() == 1 || hi > t) {
    add_constant(end);
    breaks.push_back(breaks.size() == 1 ? std::max(hi, lo + 1e-3) : hi);
  }
  return PiecewisePolynomial(kDeg, std::move(breaks), std::move(coeffs));
}

PiecewisePolynomial PathFromPieces(std::span<const Poly4dPiece> pieces,
                                   const Eigen::Vector3d& start, double start_time_s,
                                   double show_end_s) {
  const DecodedPart part{start_time_s, std::vector<Poly4dPiece>(pieces.begin(), pieces.end())};
  return PathFromParts(std::span<const DecodedPart>(&part, 1), start, show_end_s);
}

// The firmware's position at show time t flying `parts` in turn (t >= the first start).
Eigen::Vector3d EvaluateParts(std::span<const DecodedPart> parts, double t) {
  std::size_t k = 0;
  while (k + 1 < parts.size() && parts[k + 1].start_time_s <= t) ++k;
  const DecodedPart& part = parts[k];
  return EvaluatePoly4d(part.pieces, static_cast<float>(t - part.start_time_s)).cast<double>();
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

// A run of consecutive fit segments [first, end) flown as one trajectory part.
struct PartPlan {
  std::size_t first = 0;
  std::size_t end = 0;
  long start_ms = 0;  // from the flight window's begin
  long duration_ms = 0;
};

// Cuts `count` segments into consecutive parts, each the longest run that `fits(first, end)`
// accepts (a single segment always fits: kMaxPartBytes holds 34 degree-7 segments or 15 poly4d
// pieces), starting where the previous part ends.
template <typename Fits>
std::vector<PartPlan> PlanParts(const FittedPath& fit, std::size_t count, Fits&& fits) {
  std::vector<PartPlan> parts;
  std::size_t first = 0;
  long at_ms = 0;
  while (first < count) {
    std::size_t end = first + 1;
    while (end < count && fits(first, end + 1)) ++end;
    PartPlan part{first, end, at_ms, 0};
    for (std::size_t i = first; i < end; ++i) part.duration_ms += fit.segments[i].duration_ms;
    at_ms += part.duration_ms;
    parts.push_back(part);
    first = end;
  }
  return parts;
}

// Segments [first, end) of a compressed trajectory as a trajectory of their own, starting at the
// point the firmware would have reached there flying the whole (the last stored millimetre
// point of each axis before `first`), so that the parts fly exactly what the whole would.
CompressedTrajectory CompressedSlice(const CompressedTrajectory& whole, std::size_t first,
                                     std::size_t end) {
  CompressedTrajectory part;
  part.start = whole.start;
  for (std::size_t i = 0; i < first; ++i) {
    for (std::size_t axis = 0; axis < 4; ++axis) {
      if (!whole.segments[i].points[axis].empty()) {
        part.start[axis] = whole.segments[i].points[axis].back();
      }
    }
  }
  part.segments.assign(whole.segments.begin() + static_cast<std::ptrdiff_t>(first),
                       whole.segments.begin() + static_cast<std::ptrdiff_t>(end));
  return part;
}

std::size_t CompressedSegmentBytes(const CompressedSegment& segment) {
  std::size_t size = 3;
  for (const auto& axis : segment.points) size += 2 * axis.size();
  return size;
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
                                              double allowed_jump_m, DroneFault* fault) {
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
      *fault = DroneFault{drone, bp[static_cast<std::size_t>(i)]};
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

// The drones (and times) where a certificate fails its limits.
std::vector<DroneFault> CertificateFaults(const SafetyCertificate& c) {
  std::vector<DroneFault> faults;
  const auto add = [&](const Extreme& e, bool violated) {
    if (!violated || e.drone < 0) return;
    faults.push_back(DroneFault{e.drone, e.time_s});
    if (e.other_drone >= 0) faults.push_back(DroneFault{e.other_drone, e.time_s});
  };
  add(c.min_envelope_distance, c.min_envelope_distance.value < 1.0);
  add(c.max_speed_mps, c.max_speed_mps.value > c.limits.max_speed_mps);
  add(c.max_accel_mps2, c.max_accel_mps2.value > c.limits.max_accel_mps2);
  add(c.min_geofence_margin_m, c.min_geofence_margin_m.value < 0.0);
  for (const Diagnostic& d : c.diagnostics) {
    if (d.severity == Severity::kError && d.drone) faults.push_back(DroneFault{*d.drone, d.time_s});
  }
  return faults;
}

// Checks the per-drone fit errors against the bound, then runs the verifier. `v` receives the
// worst fit (also when a check fails) and the certificate; `faults` the drones that fail.
// `jump_allowance_m`: per drone, the jump CloseFloatJumps accepts where pieces meet (empty or
// negative: the float32 coefficient bound).
Expected<void> Verify(ExportFormat format, const Show& show, std::vector<PiecewisePolynomial> paths,
                      const std::vector<FitError>& fits,
                      const std::vector<double>& jump_allowance_m, const ExportParams& params,
                      const Verifier& verify, const SampleSet* samples, const Progress& progress,
                      Verified& v, std::vector<DroneFault>& faults) {
  std::vector<std::string> over;
  std::size_t over_count = 0;
  for (std::size_t k = 0; k < fits.size(); ++k) {
    if (fits[k].value > v.fit.value || v.fit_drone < 0) {
      v.fit = fits[k];
      v.fit_drone = static_cast<int>(k);
    }
    if (fits[k].value > params.max_fit_error_m) {
      ++over_count;
      faults.push_back(DroneFault{static_cast<int>(k), fits[k].time_s});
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
    DroneFault fault;
    auto closed = CloseFloatJumps(paths[k], static_cast<int>(k),
                                  k < jump_allowance_m.size() ? jump_allowance_m[k] : -1.0, &fault);
    if (!closed) {
      faults.push_back(fault);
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
  v.certificate = std::move(*certificate);
  if (!v.certificate.passed) {
    faults = CertificateFaults(v.certificate);
    return tl::unexpected(Infeasible(name +
                                     " export not written: the decoded trajectories fail the "
                                     "safety certificate: " +
                                     CertificateFailureText(v.certificate)));
  }
  return {};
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

bool ExportResult::AllPassed() const {
  return std::all_of(formats.begin(), formats.end(),
                     [](const FormatSummary& f) { return f.passed; });
}

bool ExportResult::AnyPassed() const {
  return std::any_of(formats.begin(), formats.end(),
                     [](const FormatSummary& f) { return f.passed; });
}

std::optional<Error> ExportResult::Failure() const {
  if (AllPassed()) return std::nullopt;
  std::string failed;
  std::string written;
  int failed_count = 0;
  for (const FormatSummary& f : formats) {
    const std::string name(ExportFormatName(f.format));
    if (f.passed) {
      written += (written.empty() ? "" : ", ") + name;
    } else {
      ++failed_count;
      failed += (failed.empty() ? "" : " | ") + f.failure;
    }
  }
  std::string message = std::to_string(failed_count) + " of " + std::to_string(formats.size()) +
                        " export format(s) failed and were not written: " + failed;
  message += written.empty() ? "; nothing was written" : "; written and verified: " + written;
  return Error{ErrorCode::kInfeasible, message};
}

nlohmann::json ExportResult::Summary() const {
  nlohmann::json j;
  j["format"] = "swan-export";
  j["version"] = 2;
  j["passed"] = AllPassed();
  j["failed_formats"] = nlohmann::json::array();
  j["formats"] = nlohmann::json::array();
  for (const FormatSummary& f : formats) {
    nlohmann::json s;
    s["format"] = ExportFormatName(f.format);
    s["status"] = f.passed ? "passed" : "failed";
    if (!f.passed) {
      j["failed_formats"].push_back(ExportFormatName(f.format));
      s["failure"] = f.failure;
    }
    s["failed_drones"] = nlohmann::json::array();
    for (const DroneFault& d : f.failed_drones) {
      nlohmann::json fault = {{"drone", d.drone}};
      if (d.time_s) fault["time_s"] = *d.time_s;
      s["failed_drones"].push_back(std::move(fault));
    }
    s["total_bytes"] = f.total_bytes;
    s["max_fit_error_m"] = f.max_fit_error_m;
    s["worst_fit_drone"] = f.worst_fit_drone;
    s["worst_fit_time_s"] = f.worst_fit_time_s;
    s["max_colour_error_levels"] = f.max_colour_error_levels;
    s["certificate_passed"] = f.passed && f.certificate.passed;
    s["min_envelope_distance"] = f.certificate.min_envelope_distance.value;
    s["max_speed_mps"] = f.certificate.max_speed_mps.value;
    s["max_accel_mps2"] = f.certificate.max_accel_mps2.value;
    s["details"] = f.details;
    j["formats"].push_back(std::move(s));
  }
  return j;
}

namespace {

// One trajectory part's bytes as the firmware reads them; `first` receives its start point.
Expected<DecodedPart> DecodePart(std::span<const std::uint8_t> bytes, bool compressed,
                                 double start_time_s, Eigen::Vector3d& first) {
  DecodedPart d;
  d.start_time_s = start_time_s;
  if (compressed) {
    auto traj = DecodeCompressed(bytes);
    if (!traj) return tl::unexpected(traj.error());
    d.pieces = CompressedToPoly4d(*traj);
    first = CompressedStartPoint(*traj).cast<double>();
  } else {
    auto pieces = DecodePoly4d(bytes);
    if (!pieces) return tl::unexpected(pieces.error());
    d.pieces = std::move(*pieces);
    first = EvaluatePoly4d(d.pieces, 0.0f).cast<double>();
  }
  return d;
}

}  // namespace

Expected<PiecewisePolynomial> DecodeCrazyflieParts(std::span<const CrazyfliePartBytes> parts,
                                                   double show_end_s) {
  if (parts.empty()) {
    return MakeError(ErrorCode::kInvalidArgument, "a Crazyflie trajectory needs at least one part");
  }
  std::vector<DecodedPart> decoded;
  Eigen::Vector3d start = Eigen::Vector3d::Zero();
  for (std::size_t k = 0; k < parts.size(); ++k) {
    const CrazyfliePartBytes& part = parts[k];
    const std::string which = "trajectory part " + std::to_string(k);
    if (!std::isfinite(part.start_time_s) ||
        (k > 0 && !(part.start_time_s > parts[k - 1].start_time_s))) {
      return MakeError(ErrorCode::kCorruptData,
                       which + ": part start times must be finite and increase");
    }
    Eigen::Vector3d first;
    auto d = DecodePart(part.bytes, part.compressed, part.start_time_s, first);
    if (!d) return tl::unexpected(d.error().WithContext(which));
    if (k == 0) start = first;
    decoded.push_back(std::move(*d));
  }
  return PathFromParts(decoded, start, show_end_s);
}

Expected<PiecewisePolynomial> DecodeCrazyflieTrajectory(std::span<const std::uint8_t> bytes,
                                                        bool compressed, double start_time_s,
                                                        double show_end_s) {
  if (!std::isfinite(start_time_s)) {
    return MakeError(ErrorCode::kInvalidArgument, "the trajectory's start time is not finite");
  }
  Eigen::Vector3d first;
  auto d = DecodePart(bytes, compressed, start_time_s, first);
  if (!d) return tl::unexpected(d.error());
  return PathFromParts(std::span<const DecodedPart>(&*d, 1), first, show_end_s);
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
  // A path the fit cannot follow fails the formats made of fits (the sampled csv format does not
  // fit); any other error is not the show's.
  std::vector<std::string> unfit;
  std::vector<DroneFault> unfit_faults;
  for (int k = 0; k < n; ++k) {
    const DroneWork& w = work[static_cast<std::size_t>(k)];
    if (!w.error) continue;
    if (w.error->code != ErrorCode::kInfeasible) return tl::unexpected(*w.error);
    unfit_faults.push_back(DroneFault{k, std::nullopt});
    if (unfit.size() < static_cast<std::size_t>(kMaxNamedDrones)) unfit.push_back(w.error->message);
  }
  progress.Report(0.4, "fitted");

  ExportResult result;
  // One format: its files and summary, or kInfeasible (with `faults`) when the show fails it.
  const auto export_format = [&](ExportFormat format, const Progress& sub,
                                 std::vector<ExportFile>& files, FormatSummary& summary,
                                 std::vector<DroneFault>& faults) -> Expected<void> {
    const std::string dir = std::string(ExportFormatName(format)) + "/";
    if (format != ExportFormat::kCsv && !unfit_faults.empty()) {
      faults = unfit_faults;
      return tl::unexpected(
          Infeasible(std::string(ExportFormatName(format)) +
                     " export not written: " + std::to_string(unfit_faults.size()) +
                     " drone path(s) cannot be fitted: " + JoinDrones(unfit, unfit_faults.size()) +
                     "; smooth the show (safety stage) or loosen export.max_fit_error_m"));
    }
    std::vector<PiecewisePolynomial> decoded(static_cast<std::size_t>(n));
    std::vector<FitError> fits(static_cast<std::size_t>(n));
    std::vector<double> jump_allowance(static_cast<std::size_t>(n), -1.0);
    std::vector<int> colour_errors(static_cast<std::size_t>(n), 0);
    std::vector<double> colour_times(static_cast<std::size_t>(n), 0.0);
    std::vector<std::optional<Error>> errors(static_cast<std::size_t>(n));
    SampleSet sample_set;

    if (format == ExportFormat::kCrazyflie) {
      // Per drone: one part when a whole encoding fits the memory, else consecutive parts.
      std::vector<std::string> long_lights;
      std::size_t long_light_count = 0;
      for (int k = 0; k < n; ++k) {
        const DroneWork& w = work[static_cast<std::size_t>(k)];
        if (w.light_program.size() > kMaxLightProgramBytes) {
          ++long_light_count;
          faults.push_back(DroneFault{k, std::nullopt});
          if (long_lights.size() < static_cast<std::size_t>(kMaxNamedDrones)) {
            long_lights.push_back(DroneName(k) + " takes " +
                                  std::to_string(w.light_program.size()) + " bytes");
          }
        }
      }
      if (long_light_count > 0) {
        return tl::unexpected(Infeasible(
            "crazyflie export not written: " + std::to_string(long_light_count) +
            " drone(s) have a light programme longer than the " +
            std::to_string(kMaxLightProgramBytes) +
            " bytes of the Crazyflie's light-program memory: " +
            JoinDrones(long_lights, long_light_count) +
            "; raise export.led_tolerance_levels (--led-tolerance) or change colours less often"));
      }
      struct EncodedPart {
        PartPlan plan;
        bool compressed = false;
        std::vector<std::uint8_t> bytes;
        int pieces = 0;
      };
      std::vector<std::vector<EncodedPart>> drone_parts(static_cast<std::size_t>(n));
      std::vector<std::vector<ExportFile>> drone_files(static_cast<std::size_t>(n));
      tbb::parallel_for(0, n, [&](int k) {
        const std::size_t i = static_cast<std::size_t>(k);
        const DroneWork& w = work[i];
        const DroneTrack& drone = show.drones[i];
        auto& parts = drone_parts[i];
        const std::size_t segments = w.fit.segments.size();
        const bool whole_compressed =
            w.compressed && w.compressed_bytes <= kTrajectoryMemoryBytes - kCrcPrefixBytes;
        if (static_cast<int>(w.poly4d.size()) <= kMaxPoly4dPieces) {
          PartPlan plan{0, segments, 0, 0};
          for (const BezierSegment& seg : w.fit.segments) plan.duration_ms += seg.duration_ms;
          parts.push_back(
              EncodedPart{plan, false, EncodePoly4d(w.poly4d), static_cast<int>(w.poly4d.size())});
        } else if (w.compressed) {
          std::vector<PartPlan> plans;
          if (whole_compressed) {
            plans = PlanParts(w.fit, segments, [](std::size_t, std::size_t) { return true; });
          } else {
            std::vector<std::size_t> prefix(segments + 1, 0);
            for (std::size_t s = 0; s < segments; ++s) {
              prefix[s + 1] = prefix[s] + CompressedSegmentBytes(w.compressed->segments[s]);
            }
            plans = PlanParts(w.fit, segments, [&](std::size_t first, std::size_t end) {
              return kCompressedStartBytes + kCompressedTerminatorBytes + prefix[end] -
                         prefix[first] <=
                     kMaxPartBytes;
            });
          }
          for (const PartPlan& plan : plans) {
            auto encoded = EncodeCompressed(CompressedSlice(*w.compressed, plan.first, plan.end));
            if (!encoded) {
              errors[i] = encoded.error().WithContext(DroneName(k));
              return;
            }
            parts.push_back(EncodedPart{plan, true, std::move(*encoded),
                                        static_cast<int>(plan.end - plan.first)});
          }
        } else {
          // Outside the compressed format's range: raw poly4d parts (float coordinates).
          const auto plans = PlanParts(w.fit, segments, [](std::size_t first, std::size_t end) {
            return static_cast<int>(end - first) <= kMaxPartPoly4dPieces;
          });
          for (const PartPlan& plan : plans) {
            const std::span<const Poly4dPiece> slice(w.poly4d.data() + plan.first,
                                                     plan.end - plan.first);
            parts.push_back(
                EncodedPart{plan, false, EncodePoly4d(slice), static_cast<int>(slice.size())});
          }
        }
        // Decode what was written, as the firmware will.
        std::vector<DecodedPart> back;
        Eigen::Vector3d start = w.fit.start_m;
        for (std::size_t p = 0; p < parts.size(); ++p) {
          Eigen::Vector3d first;
          auto part = DecodePart(parts[p].bytes, parts[p].compressed,
                                 w.window.begin_s + parts[p].plan.start_ms / 1000.0, first);
          if (!part) {
            errors[i] = part.error().WithContext(DroneName(k));
            return;
          }
          back.push_back(std::move(*part));
          if (p == 0) start = first;
          // Compressed pieces share their end control point, so their exact curves meet; the
          // jump is the firmware's float32 Bezier-to-polynomial conversion (up to 1 mm tens of
          // metres from the origin), which is what it flies and what the fit error measures.
          if (parts[p].compressed) jump_allowance[i] = params.max_fit_error_m;
        }
        fits[i] = MeasureFitError(drone.path, w.window, [&](double t) -> Eigen::Vector3d {
          return EvaluateParts(back, t);
        });
        decoded[i] = PathFromParts(back, start, show_end);
        auto lights = DecodeLightProgram(w.light_program);
        const std::string stock = EncodeStockLedSchedule(w.keys);
        auto stock_back = DecodeStockLedSchedule(stock);
        if (!lights || !stock_back) {
          errors[i] = lights ? stock_back.error() : lights.error();
          return;
        }
        const ColourError program_error = MaxColourError(*lights, drone.leds, show_end);
        const ColourError stock_error = MaxColourError(*stock_back, drone.leds, show_end);
        const ColourError& worst =
            program_error.levels >= stock_error.levels ? program_error : stock_error;
        colour_errors[i] = worst.levels;
        colour_times[i] = worst.time_s;
        const std::string base = dir + DroneName(k) + "/";
        auto& out = drone_files[i];
        if (parts.size() == 1) {
          out.push_back(ExportFile{base + "trajectory.bin",
                                   std::string(parts[0].bytes.begin(), parts[0].bytes.end())});
        } else {
          for (std::size_t p = 0; p < parts.size(); ++p) {
            char name[64];
            std::snprintf(name, sizeof(name), "trajectory_part_%03zu.bin", p);
            out.push_back(
                ExportFile{base + name, std::string(parts[p].bytes.begin(), parts[p].bytes.end())});
          }
        }
        out.push_back(ExportFile{base + "lights.bin",
                                 std::string(w.light_program.begin(), w.light_program.end())});
        out.push_back(ExportFile{base + "leds.csv", stock});
      });
      for (const auto& e : errors) {
        if (e) return tl::unexpected(*e);
      }
      nlohmann::json manifest;
      manifest["format"] = "swan-crazyflie-export";
      manifest["version"] = 2;
      manifest["show_duration_s"] = show_end;
      manifest["trajectory_memory_bytes"] = kTrajectoryMemoryBytes;
      manifest["trajectory_slot_bytes"] = kTrajectorySlotBytes;
      manifest["drones"] = nlohmann::json::array();
      int poly_count = 0;
      int multi_part = 0;
      std::size_t max_parts = 0;
      std::size_t max_traj = 0;
      std::size_t max_light = 0;
      int max_pieces = 0;
      double min_inner_part_s = std::numeric_limits<double>::infinity();
      for (int k = 0; k < n; ++k) {
        const std::size_t i = static_cast<std::size_t>(k);
        const DroneWork& w = work[i];
        const auto& parts = drone_parts[i];
        const bool compressed = parts.front().compressed;
        poly_count += compressed ? 0 : 1;
        multi_part += parts.size() > 1 ? 1 : 0;
        max_parts = std::max(max_parts, parts.size());
        max_light = std::max(max_light, w.light_program.size());
        max_pieces = std::max(max_pieces, static_cast<int>(w.poly4d.size()));
        nlohmann::json d;
        d["name"] = DroneName(k);
        const std::size_t light_file = drone_files[i].size() - 2;
        if (parts.size() == 1) d["trajectory"] = drone_files[i][0].path.substr(dir.size());
        d["encoding"] = compressed ? "compressed" : "poly4d";
        d["define_trajectory_type"] = compressed ? 1 : 0;
        d["pieces"] = w.poly4d.size();
        std::size_t total_bytes = 0;
        nlohmann::json part_list = nlohmann::json::array();
        for (std::size_t p = 0; p < parts.size(); ++p) {
          const EncodedPart& part = parts[p];
          const std::size_t slot = parts.size() == 1 ? 0 : p % kTrajectorySlots;
          total_bytes += part.bytes.size();
          max_traj = std::max(max_traj, part.bytes.size());
          if (parts.size() > 1 && p > 0 && p + 1 < parts.size()) {
            min_inner_part_s = std::min(min_inner_part_s, part.plan.duration_ms / 1000.0);
          }
          part_list.push_back(
              {{"file", drone_files[i][p].path.substr(dir.size())},
               {"encoding", part.compressed ? "compressed" : "poly4d"},
               {"define_trajectory_type", part.compressed ? 1 : 0},
               {"trajectory_id", slot},
               {"memory_offset_bytes", slot * kTrajectorySlotBytes + kCrcPrefixBytes},
               {"bytes", part.bytes.size()},
               {"pieces", part.pieces},
               {"start_time_s", w.window.begin_s + part.plan.start_ms / 1000.0},
               {"duration_s", part.plan.duration_ms / 1000.0}});
        }
        d["trajectory_bytes"] = total_bytes;
        d["start_time_s"] = w.window.begin_s;
        d["duration_s"] = w.window.end_s - w.window.begin_s;
        d["flies"] = w.window.flies;
        d["home_m"] = Vec3Json(show.drones[i].pad_m, 1e-6);
        d["light_program"] = drone_files[i][light_file].path.substr(dir.size());
        d["light_program_bytes"] = w.light_program.size();
        d["stock_led_schedule"] = drone_files[i][light_file + 1].path.substr(dir.size());
        d["fit_error_m"] = fits[i].value;
        d["parts"] = std::move(part_list);
        manifest["drones"].push_back(std::move(d));
        for (auto& f : drone_files[i]) files.push_back(std::move(f));
      }
      files.push_back(ExportFile{dir + "manifest.json", manifest.dump(1) + "\n"});
      summary.details = {{"poly4d_drones", poly_count},
                         {"compressed_drones", n - poly_count},
                         {"multi_part_drones", multi_part},
                         {"max_parts", max_parts},
                         {"max_pieces", max_pieces},
                         {"max_trajectory_bytes", max_traj},
                         {"max_light_program_bytes", max_light}};
      if (multi_part > 0) {
        // Upload time the uploader has for each swap: part k + 2 goes into part k's slot while
        // part k + 1 flies.
        summary.details["min_inner_part_duration_s"] =
            std::isfinite(min_inner_part_s) ? min_inner_part_s : 0.0;
        result.diagnostics.push_back(Diagnostic{
            Severity::kInfo, "export.crazyflie-parts", std::nullopt, std::nullopt,
            std::to_string(multi_part) + " drone(s) need up to " + std::to_string(max_parts) +
                " trajectory parts (more than the 4096-byte memory holds at once): their "
                "uploader must swap parts in flight; Skybrush's on-board show cannot fly them"});
      }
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
                "(Crazyswarm2's upload during flight) or use the crazyflie export, whose "
                "manifest lists them as compressed trajectories or trajectory parts"});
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
          faults.push_back(DroneFault{k, std::nullopt});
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
        const ColourError colour = MaxColourError(d.leds, show.drones[i].leds, show_end);
        colour_errors[i] = colour.levels;
        colour_times[i] = colour.time_s;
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
        double colour_time = 0.0;
        for (double t : times) {
          const double e = (back->path.Evaluate(t) - drone.path.Evaluate(t)).norm();
          if (e > worst.value) worst = FitError{e, t};
          const Rgb a = back->leds.ColourAt(t);
          const Rgb b = drone.leds.ColourAt(t);
          for (std::size_t ch = 0; ch < 3; ++ch) {
            if (std::abs(a[ch] - b[ch]) > colour) {
              colour = std::abs(a[ch] - b[ch]);
              colour_time = t;
            }
          }
        }
        fits[i] = worst;
        colour_errors[i] = colour;
        colour_times[i] = colour_time;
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
    summary.max_colour_error_levels = worst_colour;
    if (worst_colour > params.led_tolerance_levels + kColourRoundingLevels) {
      for (int k = 0; k < n; ++k) {
        const std::size_t i = static_cast<std::size_t>(k);
        if (colour_errors[i] > params.led_tolerance_levels + kColourRoundingLevels) {
          faults.push_back(DroneFault{k, colour_times[i]});
        }
      }
      return tl::unexpected(Infeasible(
          std::string(ExportFormatName(format)) +
          " export not written: " + DroneName(worst_colour_drone) +
          "'s decoded LED colours differ by " + std::to_string(worst_colour) +
          " levels from its LED track (tolerance " + std::to_string(params.led_tolerance_levels) +
          "); raise export.led_tolerance_levels (--led-tolerance)"));
    }
    Verified verified;
    auto ok = Verify(format, show, std::move(decoded), fits, jump_allowance, params, verify,
                     sample_set.positions.empty() ? nullptr : &sample_set, sub, verified, faults);
    summary.max_fit_error_m = verified.fit.value;
    summary.worst_fit_drone = verified.fit_drone;
    summary.worst_fit_time_s = verified.fit.time_s;
    summary.certificate = std::move(verified.certificate);
    if (!ok) return ok;
    files.push_back(
        ExportFile{dir + "safety_certificate.json", CertificateText(summary.certificate)});
    summary.total_bytes = BytesUnder(files, dir);
    return {};
  };

  const std::size_t format_count = std::max<std::size_t>(1, formats.size());
  std::size_t format_index = 0;
  for (ExportFormat format : kAllExportFormats) {
    if (!want(format)) continue;
    const Progress sub = progress.Sub(0.4 + 0.6 * format_index / format_count,
                                      0.4 + 0.6 * (format_index + 1) / format_count);
    ++format_index;
    if (progress.IsCancelled()) return MakeError(ErrorCode::kCancelled, "export cancelled");
    std::vector<ExportFile> files;
    FormatSummary summary;
    summary.format = format;
    std::vector<DroneFault> faults;
    auto ok = export_format(format, sub, files, summary, faults);
    if (progress.IsCancelled()) return MakeError(ErrorCode::kCancelled, "export cancelled");
    if (!ok) {
      if (ok.error().code != ErrorCode::kInfeasible) return tl::unexpected(ok.error());
      std::stable_sort(faults.begin(), faults.end(),
                       [](const DroneFault& a, const DroneFault& b) { return a.drone < b.drone; });
      faults.erase(
          std::unique(faults.begin(), faults.end(),
                      [](const DroneFault& a, const DroneFault& b) { return a.drone == b.drone; }),
          faults.end());
      summary.passed = false;
      summary.failure = ok.error().message;
      summary.failed_drones = std::move(faults);
      summary.total_bytes = 0;
      Diagnostic d{Severity::kError, "export.format-failed", std::nullopt, std::nullopt,
                   summary.failure};
      if (summary.failed_drones.size() == 1) {
        d.drone = summary.failed_drones.front().drone;
        d.time_s = summary.failed_drones.front().time_s;
      }
      result.diagnostics.push_back(std::move(d));
    } else {
      for (auto& f : files) result.files.push_back(std::move(f));
    }
    result.formats.push_back(std::move(summary));
    sub.Report(1.0, std::string(ExportFormatName(format)));
  }
  return result;
}

Expected<void> WriteExport(const ExportResult& result, const std::filesystem::path& dir,
                           const Progress& progress) {
  for (const FormatSummary& f : result.formats) {
    if (f.passed) continue;
    const std::filesystem::path stale = dir / std::string(ExportFormatName(f.format));
    std::error_code ec;
    std::filesystem::remove_all(stale, ec);
    if (ec) {
      return MakeError(ErrorCode::kIo,
                       "cannot remove '" + stale.string() + "', the folder of the failed " +
                           std::string(ExportFormatName(f.format)) + " export: " + ec.message());
    }
  }
  for (std::size_t i = 0; i < result.files.size(); ++i) {
    if (progress.IsCancelled()) return MakeError(ErrorCode::kCancelled, "export cancelled");
    const ExportFile& file = result.files[i];
    if (auto ok = WriteFileAtomic(dir / file.path, file.bytes); !ok) return ok;
    if (i % 64 == 0) progress.Report(static_cast<double>(i) / result.files.size());
  }
  return WriteFileAtomic(dir / "export.json", result.Summary().dump(2) + "\n");
}

}  // namespace swan::export_
