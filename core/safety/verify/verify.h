// The safety verifier (issue 8): an independent check of any set of per-drone trajectories
// against a vehicle's limits, producing the SafetyCertificate of DESIGN.md §5. It knows nothing
// of how the trajectories were made (planner, MPC filter, an exported file or a flight log), so
// it can certify the ShowPlan before filtering (to show what the filter fixed), the SafeShow
// after it, and exported or logged trajectories.
//
// What is checked, over continuous show time [time_begin_s, time_end_s] (units: metres, seconds,
// world frame with z up):
//   - the minimum over pairs (i, j) and time of the normalised envelope distance
//     d_ij(t) = ||S (p_i(t) - p_j(t))||, S = diag(1/r_xy, 1/r_xy, 1/r_z); >= 1 is clear;
//   - the maximum speed ||v|| and acceleration ||a|| over drones and time;
//   - the minimum geofence margin: the distance from a drone to the nearest face of the flight
//     volume box, negative outside;
//   - that every path is continuous in position (a jump is a teleport the vehicle cannot fly).
//
// How continuous time is covered (no contact between samples is missed):
//   The range is cut into N = ceil(duration * sample_rate_hz) equal intervals of length
//   h <= 1 / sample_rate_hz. On each interval and for each drone an upper bound V_i on the
//   normalised speed ||S v_i(t)|| is computed exactly from the polynomial (Taylor expansion at the
//   interval start, the triangle inequality on its coefficients; split at breakpoints). The pair
//   distance d_ij is then Lipschitz with constant V_i + V_j on the interval, so
//     min over [a, b] of d_ij  >=  (d_ij(a) + d_ij(b) - (V_i + V_j)(b - a)) / 2.
//   Every pair-interval whose bound falls below the threshold is refined by branch and bound
//   (bisection with the same bound) until the minimum is known to within kDistanceTolerance, so
//   the reported minimum is attained at the reported time and the true minimum is at most
//   kDistanceTolerance below it. Speed, acceleration and geofence margin are found the same way
//   per drone, using bounds on the next derivative as the Lipschitz constant, piece by piece (so
//   a jump of acceleration at a breakpoint is seen from both sides).
//
// Neighbour search: at each sample the airborne drones are put into a uniform grid in
// normalised coordinates (cells sorted by key, O(n log n) per time step); a drone looks for
// partners within exact_below_envelopes + 2 V_i h, which contains every pair whose bound can fall
// below the threshold. All pairs are never enumerated (except with PairSearch::kAllPairs, a
// reference for tests that must give the identical certificate).
//
// Takeoff and landing: with ignore_grounded, a drone is left out of the pair check while it is in
// FlightPhase::kGround (on its pad, motors off; times covered by no phase span are kGround, as in
// DroneTrack). It is still checked against the geofence, the speed and the acceleration limits at
// all times. A drone with no phase spans at all is treated as airborne throughout (missing data is
// no evidence that it is on its pad). On each interval the airborne part of a drone is taken as
// the hull of its non-ground times there, which can only add checks, never remove them.
//
// Verdict: passed when the minimum envelope distance is >= 1 - kVerdictTolerance, the maximum
// speed and acceleration are <= the limits * (1 + kVerdictTolerance), the geofence margin is
// >= -kGeofenceToleranceM and no path jumps. Every violation adds an error Diagnostic: one per
// violating pair (its two drones and the first time its envelope was entered) and one per drone
// over a limit, each capped at kMaxDiagnosticsPerCheck (the first ones by time / worst first),
// plus a summary with the total count when the cap is hit.
//
// Determinism: the work is split into fixed blocks of intervals (independent of the thread
// count), run in parallel with oneTBB, and reduced in block order; drone checks are reduced in
// drone order. The same input gives the bit-identical certificate with any number of threads.
//
// Errors (never thrown): kInvalidArgument for invalid options, limits or trajectories (naming
// the field or drone); kCancelled when the progress token is cancelled.
#pragma once

#include <Eigen/Core>
#include <string>
#include <vector>

#include "core/common/error.h"
#include "core/common/progress.h"
#include "core/model/flight_phase.h"
#include "core/model/piecewise_polynomial.h"
#include "core/model/safety_certificate.h"
#include "core/model/show.h"
#include "core/model/vehicle_preset.h"

namespace swan::safety {

// How candidate pairs are found at each time step.
enum class PairSearch {
  kGrid,      // uniform spatial grid, O(n log n) per step (the default)
  kAllPairs,  // every pair, O(n^2) per step: a reference for tests and tiny swarms
};

struct VerifyOptions {
  // Samples per second of show time; at least 10x the 8 Hz MPC rate. The motion between samples
  // is bounded from the polynomials (header comment), so this sets the cost, not the accuracy.
  // (0, 100000].
  double sample_rate_hz = 80.0;
  // The checked range of show time; time_end_s = -1 means the show's duration (VerifyShow), the
  // latest path end (VerifyPaths) or the last sample (VerifySamples).
  double time_begin_s = 0.0;
  double time_end_s = -1.0;
  // Drones in FlightPhase::kGround (on their pads) are not in the air: leave them out of the pair
  // check (never out of the geofence, speed or acceleration checks).
  bool ignore_grounded = true;
  // Written into SafetyCertificate::method, e.g. "exported polynomials"; when empty the verifier
  // writes a description of its own method.
  std::string method;
  // Candidate pairs are those whose bound falls below this many envelope radii (normalised
  // distance); the minimum is exact (to kDistanceTolerance) whenever it is below it. When no pair
  // comes that close the check is repeated with 4x the threshold, up to 100, so the reported
  // minimum is exact below 100 envelope radii; beyond, it is +infinity with an info diagnostic.
  // Larger values cost more candidate pairs per step. [1, 100].
  double exact_below_envelopes = 2.0;
  PairSearch pair_search = PairSearch::kGrid;

  // kInvalidArgument naming the field.
  [[nodiscard]] Expected<void> Validate() const;
};

// Absolute tolerance of the computed extremes (normalised distance, m/s, m/s^2, m): the reported
// extreme is attained, and the true one is at most this much worse.
inline constexpr double kDistanceTolerance = 1e-6;
// Relative slack of the verdict on the envelope, speed and acceleration limits.
inline constexpr double kVerdictTolerance = 1e-6;
// Slack of the verdict on the geofence (pads lie on its floor at z = 0).
inline constexpr double kGeofenceToleranceM = 1e-9;
// Largest position jump at a breakpoint accepted as continuous.
inline constexpr double kContinuityToleranceM = 1e-6;
// Per check, at most this many per-pair or per-drone error diagnostics.
inline constexpr int kMaxDiagnosticsPerCheck = 20;

// How far below the ground (z = 0 of the flight volume) a trajectory may reach: a drone resting
// on its pad cannot go lower, so the sub-millimetre ringing of a C^2 spline fit just before
// takeoff or after landing commands it into the pad, not out of the volume. Nothing airborne is
// near this floor.
inline constexpr double kGroundContactToleranceM = 0.002;

// The certificate limits of a vehicle preset: its envelope semi-axes, max speed, max
// acceleration and flight volume, whose floor is lowered by kGroundContactToleranceM.
CertificateLimits LimitsFor(const VehiclePreset& preset);

// Verifies a show's drone paths, with the drones' phases for ignore_grounded. The certificate's
// trajectories_hash is TrajectoriesHash(show).
Expected<SafetyCertificate> VerifyShow(const Show& show, const CertificateLimits& limits,
                                       const VerifyOptions& options, const Progress& progress = {});

// Verifies bare paths. `phases` is empty (every drone airborne throughout) or holds one span list
// per path (an empty list: airborne throughout). trajectories_hash is that of a Show holding the
// paths.
Expected<SafetyCertificate> VerifyPaths(const std::vector<PiecewisePolynomial>& paths,
                                        const std::vector<std::vector<PhaseSpan>>& phases,
                                        const CertificateLimits& limits,
                                        const VerifyOptions& options,
                                        const Progress& progress = {});

// Dense samples (a flight log, a CSV export): positions[k] is a 3 x n matrix of the n drones'
// positions at time t0_s + k * dt_s (at least two samples, the same n in each). Between samples a
// drone is taken to move in a straight line at constant speed (the pair distance, speed and
// geofence margin are then exact on that polyline); the acceleration is the largest second
// difference (p[k+1] - 2 p[k] + p[k-1]) / dt^2, reported at sample k. Every drone is airborne.
Expected<SafetyCertificate> VerifySamples(const std::vector<Eigen::Matrix3Xd>& positions,
                                          double t0_s, double dt_s, const CertificateLimits& limits,
                                          const VerifyOptions& options,
                                          const Progress& progress = {});

}  // namespace swan::safety
