#include "core/safety/verify/verify.h"

#include <gtest/gtest.h>
#include <tbb/task_arena.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "core/common/rng.h"

namespace swan::safety {
namespace {

// The Crazyflie envelope (vehicle_preset.cc): 0.225 m horizontally, 0.45 m vertically.
constexpr double kRxy = 0.225;
constexpr double kRz = 0.45;
// How close a computed extreme must be to its analytic value (the verifier's own tolerance is
// kDistanceTolerance; this leaves room for rounding).
constexpr double kValueTolerance = 1e-5;
// How close the time of a computed extreme must be: near a smooth extreme the value is flat to
// second order, so a value within kDistanceTolerance pins the time to about its square root.
constexpr double kTimeTolerance = 2e-3;

CertificateLimits TestLimits(double max_speed_mps = 5.0, double max_accel_mps2 = 10.0) {
  CertificateLimits limits;
  limits.envelope_radius_xy_m = kRxy;
  limits.envelope_radius_z_m = kRz;
  limits.max_speed_mps = max_speed_mps;
  limits.max_accel_mps2 = max_accel_mps2;
  limits.geofence_min_m = {-20.0, -20.0, 0.0};
  limits.geofence_max_m = {20.0, 20.0, 10.0};
  return limits;
}

// A cubic Hermite path through (time, position, velocity) knots: C^1, one piece per knot gap.
struct Knot {
  double t;
  Eigen::Vector3d p;
  Eigen::Vector3d v;
};

PiecewisePolynomial Hermite(const std::vector<Knot>& knots) {
  std::vector<double> breakpoints;
  std::vector<double> coefficients;
  for (std::size_t k = 0; k + 1 < knots.size(); ++k) {
    const Knot& a = knots[k];
    const Knot& b = knots[k + 1];
    const double T = b.t - a.t;
    breakpoints.push_back(a.t);
    for (int axis = 0; axis < 3; ++axis) {
      const double p0 = a.p[axis], p1 = b.p[axis], v0 = a.v[axis], v1 = b.v[axis];
      coefficients.push_back(p0);
      coefficients.push_back(v0);
      coefficients.push_back((3.0 * (p1 - p0) / T - 2.0 * v0 - v1) / T);
      coefficients.push_back((2.0 * (p0 - p1) / T + v0 + v1) / (T * T));
    }
  }
  breakpoints.push_back(knots.back().t);
  return PiecewisePolynomial(3, breakpoints, coefficients);
}

// Straight motion p0 + v t over [0, end_s], as a cubic with a breakpoint every `piece_s`.
PiecewisePolynomial Line(const Eigen::Vector3d& p0, const Eigen::Vector3d& v, double end_s,
                         double piece_s = 0.7) {
  std::vector<Knot> knots;
  for (double t = 0.0; t < end_s - 1e-9; t += piece_s) knots.push_back({t, p0 + v * t, v});
  knots.push_back({end_s, p0 + v * end_s, v});
  return Hermite(knots);
}

// One polynomial piece per axis over [0, end_s]: coefficients[axis] are power-basis c_0..c_n.
PiecewisePolynomial Polynomial(const std::array<std::vector<double>, 3>& c, double end_s) {
  const std::size_t terms = c[0].size();
  std::vector<double> coefficients;
  for (const auto& axis : c) {
    EXPECT_EQ(axis.size(), terms);
    coefficients.insert(coefficients.end(), axis.begin(), axis.end());
  }
  return PiecewisePolynomial(static_cast<int>(terms) - 1, {0.0, end_s}, coefficients);
}

double Normalised(const Eigen::Vector3d& d) {
  return std::hypot(d.x() / kRxy, d.y() / kRxy, d.z() / kRz);
}

bool HasDiagnostic(const SafetyCertificate& cert, const std::string& code) {
  return std::any_of(cert.diagnostics.begin(), cert.diagnostics.end(),
                     [&](const Diagnostic& d) { return d.code == code; });
}

TEST(VerifyTest, TwoDronesPassingEachOtherAreFoundAtTheAnalyticClosestDistanceAndTime) {
  // Head-on along x at 1 m/s each, offset 0.3 m in y and 0.2 m in z: closest at t = 5 s.
  const Eigen::Vector3d offset(0.0, 0.3, 0.2);
  const std::vector<PiecewisePolynomial> paths = {
      Line({-5.0, 0.0, 1.0}, {1.0, 0.0, 0.0}, 10.0),
      Line(Eigen::Vector3d(5.0, 0.0, 1.0) + offset, {-1.0, 0.0, 0.0}, 10.0, 0.45)};
  auto cert = VerifyPaths(paths, {}, TestLimits(), VerifyOptions{});
  ASSERT_TRUE(cert) << cert.error().message;
  EXPECT_NEAR(cert->min_envelope_distance.value, Normalised(offset), kValueTolerance);
  EXPECT_NEAR(cert->min_envelope_distance.time_s, 5.0, kTimeTolerance);
  EXPECT_EQ(cert->min_envelope_distance.drone, 0);
  EXPECT_EQ(cert->min_envelope_distance.other_drone, 1);
  EXPECT_TRUE(cert->passed);
  EXPECT_NEAR(cert->max_speed_mps.value, 1.0, kValueTolerance);
  EXPECT_FALSE(cert->trajectories_hash.empty());
}

TEST(VerifyTest, AFastCrossingBetweenTwoSamplesIsStillCaught) {
  // Drone 0 crosses x = 0 at 40 m/s exactly half-way between two 80 Hz samples, 5 cm from the
  // hovering drone 1: at the samples it is 0.25 m away (> the 0.225 m envelope).
  constexpr double kSpeed = 40.0;
  constexpr double kRate = 80.0;
  const double crossing = 1.0 + 0.5 / kRate;
  const std::vector<PiecewisePolynomial> paths = {
      Line({-kSpeed * crossing, 0.0, 1.0}, {kSpeed, 0.0, 0.0}, 2.0),
      Line({0.0, 0.05, 1.0}, Eigen::Vector3d::Zero(), 2.0)};
  // Sampling alone would pass: every sampled distance is above one envelope radius.
  double sampled_min = 1e9;
  for (int k = 0; k <= 160; ++k) {
    const double t = k / kRate;
    sampled_min = std::min(sampled_min, Normalised(paths[0].Evaluate(t) - paths[1].Evaluate(t)));
  }
  ASSERT_GT(sampled_min, 1.0);

  VerifyOptions options;
  options.sample_rate_hz = kRate;
  CertificateLimits limits = TestLimits(/*max_speed_mps=*/50.0);
  limits.geofence_min_m.x() = -100.0;
  limits.geofence_max_m.x() = 100.0;
  auto cert = VerifyPaths(paths, {}, limits, options);
  ASSERT_TRUE(cert) << cert.error().message;
  EXPECT_FALSE(cert->passed);
  EXPECT_NEAR(cert->min_envelope_distance.value, 0.05 / kRxy, kValueTolerance);
  EXPECT_NEAR(cert->min_envelope_distance.time_s, crossing, 1e-6);
  // The first contact: |x| = sqrt(r^2 - 0.05^2) before the crossing.
  const double first = crossing - std::sqrt(kRxy * kRxy - 0.05 * 0.05) / kSpeed;
  bool found = false;
  for (const Diagnostic& d : cert->diagnostics) {
    if (d.code != "verify.envelope") continue;
    found = true;
    EXPECT_EQ(d.drone, 0);
    ASSERT_TRUE(d.time_s.has_value());
    EXPECT_NEAR(*d.time_s, first, 1e-6);
  }
  EXPECT_TRUE(found);
}

TEST(VerifyTest, ADroneLeavingTheGeofenceFailsWithTheAnalyticMargin) {
  // z(t) = 0.5 + 2 t - 0.5 t^2 peaks at 2.5 m at t = 2 s; the fence's ceiling is at 2 m.
  CertificateLimits limits = TestLimits();
  limits.geofence_max_m.z() = 2.0;
  const std::vector<PiecewisePolynomial> paths = {
      Polynomial({{{1.0, 0.0, 0.0}, {1.0, 0.0, 0.0}, {0.5, 2.0, -0.5}}}, 4.0),
      PiecewisePolynomial::Constant({5.0, 5.0, 0.0}, 0.0, 4.0, 3)};  // on its pad
  auto cert = VerifyPaths(paths, {}, limits, VerifyOptions{});
  ASSERT_TRUE(cert) << cert.error().message;
  EXPECT_FALSE(cert->passed);
  EXPECT_NEAR(cert->min_geofence_margin_m.value, -0.5, kValueTolerance);
  EXPECT_NEAR(cert->min_geofence_margin_m.time_s, 2.0, kTimeTolerance);
  EXPECT_EQ(cert->min_geofence_margin_m.drone, 0);
  EXPECT_TRUE(HasDiagnostic(*cert, "verify.geofence"));
}

TEST(VerifyTest, ADroneOnItsPadAtTheFloorOfTheGeofencePasses) {
  const std::vector<PiecewisePolynomial> paths = {
      PiecewisePolynomial::Constant({1.0, 1.0, 0.0}, 0.0, 4.0, 3)};
  auto cert = VerifyPaths(paths, {}, TestLimits(), VerifyOptions{});
  ASSERT_TRUE(cert) << cert.error().message;
  EXPECT_TRUE(cert->passed);
  EXPECT_DOUBLE_EQ(cert->min_geofence_margin_m.value, 0.0);
}

TEST(VerifyTest, SpeedAndAccelerationExtremesMatchTheirAnalyticValues) {
  // x(t) = t^3/3 - t^4/12 on [0, 2]: v = t^2 - t^3/3 peaks at the end (4/3 at t = 2) and
  // a = 2t - t^2 peaks inside (1 at t = 1).
  const std::vector<PiecewisePolynomial> x_drone = {Polynomial(
      {{{0.0, 0.0, 0.0, 1.0 / 3.0, -1.0 / 12.0}, {0, 0, 0, 0, 0}, {1, 0, 0, 0, 0}}}, 2.0)};
  auto cert = VerifyPaths(x_drone, {}, TestLimits(), VerifyOptions{});
  ASSERT_TRUE(cert) << cert.error().message;
  EXPECT_NEAR(cert->max_speed_mps.value, 4.0 / 3.0, kValueTolerance);
  EXPECT_NEAR(cert->max_speed_mps.time_s, 2.0, kTimeTolerance);
  EXPECT_NEAR(cert->max_accel_mps2.value, 1.0, kValueTolerance);
  EXPECT_NEAR(cert->max_accel_mps2.time_s, 1.0, kTimeTolerance);

  // y(t) = 3t^2 - t^3: v = 6t - 3t^2 peaks inside (3 at t = 1); over the 2 m/s limit.
  const std::vector<PiecewisePolynomial> y_drone = {
      Polynomial({{{0, 0, 0, 0}, {0, 0, 3.0, -1.0}, {1, 0, 0, 0}}}, 2.0)};
  auto fast = VerifyPaths(y_drone, {}, TestLimits(/*max_speed_mps=*/2.0), VerifyOptions{});
  ASSERT_TRUE(fast) << fast.error().message;
  EXPECT_NEAR(fast->max_speed_mps.value, 3.0, kValueTolerance);
  EXPECT_NEAR(fast->max_speed_mps.time_s, 1.0, kTimeTolerance);
  EXPECT_NEAR(fast->max_accel_mps2.value, 6.0, kValueTolerance);
  EXPECT_FALSE(fast->passed);
  EXPECT_TRUE(HasDiagnostic(*fast, "verify.speed"));
}

// Random C^1 swarms in a small box, so that many pairs come close.
std::vector<PiecewisePolynomial> RandomSwarm(int drones, std::uint64_t seed, double box_m = 2.0) {
  Rng rng(seed);
  std::vector<PiecewisePolynomial> paths;
  for (int d = 0; d < drones; ++d) {
    std::vector<Knot> knots;
    for (int k = 0; k <= 3; ++k) {
      knots.push_back({static_cast<double>(k),
                       {rng.Uniform(0.0, box_m), rng.Uniform(0.0, box_m), rng.Uniform(0.5, 1.5)},
                       {rng.Uniform(-1.0, 1.0), rng.Uniform(-1.0, 1.0), rng.Uniform(-0.5, 0.5)}});
    }
    paths.push_back(Hermite(knots));
  }
  return paths;
}

TEST(VerifyTest, TheGridFindsExactlyWhatAllPairsFindOnRandomSwarms) {
  for (std::uint64_t seed : {1u, 2u, 3u}) {
    const auto paths = RandomSwarm(30, seed);
    VerifyOptions grid;
    VerifyOptions all = grid;
    all.pair_search = PairSearch::kAllPairs;
    auto a = VerifyPaths(paths, {}, TestLimits(), grid);
    auto b = VerifyPaths(paths, {}, TestLimits(), all);
    ASSERT_TRUE(a && b);
    EXPECT_EQ(nlohmann::json(*a).dump(), nlohmann::json(*b).dump()) << "seed " << seed;
  }
}

TEST(VerifyTest, TheMinimumDistanceAgreesWithDenseBruteForceSampling) {
  // Brute force: every pair at 20 kHz. Its minimum is attained, so it is >= the true one, and
  // at most (max relative normalised speed) * dt / 2 above it.
  constexpr double kDt = 5e-5;
  constexpr double kMaxRelativeSpeed = 40.0;  // normalised, generous for these swarms
  constexpr double kBruteForceGap = kMaxRelativeSpeed * kDt / 2;
  const auto paths = RandomSwarm(12, 7, 3.0);
  auto cert = VerifyPaths(paths, {}, TestLimits(), VerifyOptions{});
  ASSERT_TRUE(cert) << cert.error().message;
  ASSERT_LT(cert->min_envelope_distance.value, VerifyOptions{}.exact_below_envelopes);
  double brute = 1e9;
  double brute_speed = 0.0;
  std::vector<Eigen::Vector3d> p(paths.size());
  for (double t = 0.0; t <= 3.0; t += kDt) {
    for (std::size_t d = 0; d < paths.size(); ++d) {
      p[d] = paths[d].Evaluate(t);
      brute_speed = std::max(brute_speed, paths[d].Evaluate(t, 1).norm());
    }
    for (std::size_t i = 0; i < p.size(); ++i) {
      for (std::size_t j = i + 1; j < p.size(); ++j)
        brute = std::min(brute, Normalised(p[i] - p[j]));
    }
  }
  EXPECT_LE(cert->min_envelope_distance.value, brute + kDistanceTolerance);
  EXPECT_GE(cert->min_envelope_distance.value, brute - kBruteForceGap - kDistanceTolerance);
  EXPECT_GE(cert->max_speed_mps.value, brute_speed - kDistanceTolerance);
  EXPECT_LE(cert->max_speed_mps.value, brute_speed + 1e-3);
}

TEST(VerifyTest, TheCertificateIsBitIdenticalWithOneAndTwoThreads) {
  const auto paths = RandomSwarm(120, 11, 6.0);
  auto run = [&](int threads) {
    tbb::task_arena arena(threads);
    std::string json;
    arena.execute([&] {
      auto cert = VerifyPaths(paths, {}, TestLimits(), VerifyOptions{});
      EXPECT_TRUE(cert);
      if (cert) json = nlohmann::json(*cert).dump();
    });
    return json;
  };
  const std::string one = run(1);
  EXPECT_FALSE(one.empty());
  EXPECT_EQ(one, run(2));
}

TEST(VerifyTest, DronesOnTheirPadsAreLeftOutOfThePairCheckOnlyWhenAskedTo) {
  // Two pads 0.1 m apart; drone 1 takes off at t = 2 s and climbs away at 0.5 m/s.
  std::vector<PiecewisePolynomial> paths = {
      PiecewisePolynomial::Constant({0.0, 0.0, 0.0}, 0.0, 4.0, 3),
      Hermite({{0.0, {0.1, 0.0, 0.0}, Eigen::Vector3d::Zero()},
               {2.0, {0.1, 0.0, 0.0}, Eigen::Vector3d::Zero()},
               {4.0, {0.1, 0.0, 1.0}, {0.0, 0.0, 0.5}}})};
  const std::vector<std::vector<PhaseSpan>> phases = {{{0.0, 4.0, FlightPhase::kGround}},
                                                      {{2.0, 4.0, FlightPhase::kTakeoff}}};
  VerifyOptions options;
  auto grounded = VerifyPaths(paths, phases, TestLimits(), options);
  ASSERT_TRUE(grounded) << grounded.error().message;
  EXPECT_TRUE(grounded->passed);
  EXPECT_EQ(grounded->min_envelope_distance.drone, -1);

  options.ignore_grounded = false;
  auto all = VerifyPaths(paths, phases, TestLimits(), options);
  ASSERT_TRUE(all) << all.error().message;
  EXPECT_FALSE(all->passed);
  EXPECT_NEAR(all->min_envelope_distance.value, 0.1 / kRxy, kValueTolerance);
}

TEST(VerifyTest, AGroundedDroneMeetsATakingOffNeighbourOnceBothAreAirborne) {
  // Drone 1 is airborne from t = 1 s; drone 0 from t = 3 s; they sit 0.1 m apart until 3.5 s.
  std::vector<PiecewisePolynomial> paths = {
      PiecewisePolynomial::Constant({0.0, 0.0, 1.0}, 0.0, 4.0, 3),
      Hermite({{0.0, {0.1, 0.0, 1.0}, Eigen::Vector3d::Zero()},
               {3.5, {0.1, 0.0, 1.0}, Eigen::Vector3d::Zero()},
               {4.0, {1.1, 0.0, 1.0}, Eigen::Vector3d::Zero()}})};
  const std::vector<std::vector<PhaseSpan>> phases = {{{3.0, 4.0, FlightPhase::kActive}},
                                                      {{1.0, 4.0, FlightPhase::kActive}}};
  auto cert = VerifyPaths(paths, phases, TestLimits(), VerifyOptions{});
  ASSERT_TRUE(cert) << cert.error().message;
  EXPECT_FALSE(cert->passed);
  bool found = false;
  for (const Diagnostic& d : cert->diagnostics) {
    if (d.code != "verify.envelope") continue;
    found = true;
    ASSERT_TRUE(d.time_s.has_value());
    EXPECT_NEAR(*d.time_s, 3.0, 1e-9);  // the moment both are in the air
  }
  EXPECT_TRUE(found);
}

TEST(VerifyTest, DenseSamplesAreCheckedAsStraightSegments) {
  // The head-on pass of the first test, sampled at 10 Hz.
  const Eigen::Vector3d offset(0.0, 0.3, 0.0);
  std::vector<Eigen::Matrix3Xd> samples;
  for (int k = 0; k <= 100; ++k) {
    const double t = 0.1 * k;
    Eigen::Matrix3Xd p(3, 2);
    p.col(0) = Eigen::Vector3d(-5.05 + t, 0.0, 1.0);
    p.col(1) = Eigen::Vector3d(5.05 - t, 0.0, 1.0) + offset;
    samples.push_back(p);
  }
  // Closest at t = 5.05 s, between two samples.
  auto cert = VerifySamples(samples, 0.0, 0.1, TestLimits(), VerifyOptions{});
  ASSERT_TRUE(cert) << cert.error().message;
  EXPECT_NEAR(cert->min_envelope_distance.value, Normalised(offset), kValueTolerance);
  EXPECT_NEAR(cert->min_envelope_distance.time_s, 5.05, 1e-6);
  EXPECT_NEAR(cert->max_speed_mps.value, 1.0, kValueTolerance);
  EXPECT_NEAR(cert->max_accel_mps2.value, 0.0, kValueTolerance);
  EXPECT_TRUE(cert->passed);
}

TEST(VerifyTest, ManyViolatingPairsGiveCappedDiagnosticsAndACount) {
  // 12 drones hovering at one point: 66 pairs in contact all show.
  std::vector<PiecewisePolynomial> paths;
  for (int d = 0; d < 12; ++d) {
    paths.push_back(PiecewisePolynomial::Constant({0.01 * d, 0.0, 1.0}, 0.0, 1.0, 3));
  }
  auto cert = VerifyPaths(paths, {}, TestLimits(), VerifyOptions{});
  ASSERT_TRUE(cert) << cert.error().message;
  EXPECT_FALSE(cert->passed);
  const auto pairs = std::count_if(cert->diagnostics.begin(), cert->diagnostics.end(),
                                   [](const Diagnostic& d) { return d.code == "verify.envelope"; });
  EXPECT_EQ(pairs, kMaxDiagnosticsPerCheck);
  bool counted = false;
  for (const Diagnostic& d : cert->diagnostics) {
    if (d.code == "verify.envelope-count") {
      counted = true;
      EXPECT_NE(d.message.find("66 pairs"), std::string::npos) << d.message;
    }
  }
  EXPECT_TRUE(counted);
}

TEST(VerifyTest, AJumpInAPathFailsTheCertificate) {
  const PiecewisePolynomial path(0, {0.0, 1.0, 2.0},
                                 {0.0, 0.0, 1.0, /*second piece*/ 0.5, 0.0, 1.0});
  auto cert = VerifyPaths({path}, {}, TestLimits(), VerifyOptions{});
  ASSERT_TRUE(cert) << cert.error().message;
  EXPECT_FALSE(cert->passed);
  EXPECT_TRUE(HasDiagnostic(*cert, "verify.path-jump"));
}

TEST(VerifyTest, DronesFarApartStillGetTheirExactMinimumDistance) {
  // 5 m apart is 22.2 envelope radii, beyond the default threshold: the check widens it.
  const std::vector<PiecewisePolynomial> near = {
      PiecewisePolynomial::Constant({0.0, 0.0, 1.0}, 0.0, 2.0, 3),
      Line({5.0, 0.0, 1.0}, {0.0, 0.0, 0.5}, 2.0)};
  auto cert = VerifyPaths(near, {}, TestLimits(), VerifyOptions{});
  ASSERT_TRUE(cert) << cert.error().message;
  EXPECT_NEAR(cert->min_envelope_distance.value, 5.0 / kRxy, kValueTolerance);
  EXPECT_NEAR(cert->min_envelope_distance.time_s, 0.0, 1e-9);
  EXPECT_TRUE(cert->passed);

  // 30 m apart is beyond 100 envelope radii: nothing measured, said so, and still a pass.
  const std::vector<PiecewisePolynomial> far = {
      PiecewisePolynomial::Constant({0.0, 0.0, 1.0}, 0.0, 2.0, 3),
      PiecewisePolynomial::Constant({30.0, 0.0, 1.0}, 0.0, 2.0, 3)};
  CertificateLimits limits = TestLimits();
  limits.geofence_max_m.x() = 40.0;
  auto none = VerifyPaths(far, {}, limits, VerifyOptions{});
  ASSERT_TRUE(none) << none.error().message;
  EXPECT_TRUE(std::isinf(none->min_envelope_distance.value));
  EXPECT_EQ(none->min_envelope_distance.drone, -1);
  EXPECT_TRUE(HasDiagnostic(*none, "verify.far-apart"));
  EXPECT_TRUE(none->passed);
}

TEST(VerifyTest, InvalidOptionsAndLimitsAreRejectedNamingTheField) {
  const std::vector<PiecewisePolynomial> paths = {
      PiecewisePolynomial::Constant({0.0, 0.0, 1.0}, 0.0, 1.0)};
  VerifyOptions options;
  options.sample_rate_hz = 0.0;
  auto bad_rate = VerifyPaths(paths, {}, TestLimits(), options);
  ASSERT_FALSE(bad_rate);
  EXPECT_EQ(bad_rate.error().code, ErrorCode::kInvalidArgument);
  EXPECT_NE(bad_rate.error().message.find("sample_rate_hz"), std::string::npos);

  CertificateLimits limits = TestLimits();
  limits.envelope_radius_z_m = 0.0;
  auto bad_limits = VerifyPaths(paths, {}, limits, VerifyOptions{});
  ASSERT_FALSE(bad_limits);
  EXPECT_EQ(bad_limits.error().code, ErrorCode::kInvalidArgument);

  VerifyOptions empty_range;
  empty_range.time_begin_s = 2.0;
  auto bad_range = VerifyPaths(paths, {}, TestLimits(), empty_range);
  ASSERT_FALSE(bad_range);
  EXPECT_NE(bad_range.error().message.find("time_end_s"), std::string::npos);
}

TEST(VerifyTest, LimitsForAPresetCopyItsEnvelopeSpeedAccelerationAndVolume) {
  auto preset = FindVehiclePreset("crazyflie-indoor");
  ASSERT_TRUE(preset);
  const CertificateLimits limits = LimitsFor(*preset);
  EXPECT_EQ(limits.envelope_radius_xy_m, preset->envelope_xy_m);
  EXPECT_EQ(limits.envelope_radius_z_m, preset->envelope_z_m);
  EXPECT_EQ(limits.max_speed_mps, preset->max_speed_mps);
  EXPECT_EQ(limits.max_accel_mps2, preset->max_accel_mps2);
  EXPECT_EQ(limits.geofence_min_m.head<2>(), preset->flight_volume_m.min().head<2>());
  EXPECT_DOUBLE_EQ(limits.geofence_min_m.z(),
                   preset->flight_volume_m.min().z() - kGroundContactToleranceM);
  EXPECT_EQ(limits.geofence_max_m, preset->flight_volume_m.max());
}

TEST(VerifyTest, VerifyShowUsesTheShowDurationAndHash) {
  Show show;
  show.duration_s = 3.0;
  show.vehicle_preset = "crazyflie-sim";
  DroneTrack a;
  a.path = Line({0.0, 0.0, 1.0}, {0.5, 0.0, 0.0}, 3.0);
  a.phases = {{0.0, 3.0, FlightPhase::kActive}};
  DroneTrack b = a;
  b.path = Line({0.0, 0.4, 1.0}, {0.5, 0.0, 0.0}, 3.0);
  show.drones = {a, b};
  VerifyOptions options;
  options.method = "test polynomials";
  auto cert = VerifyShow(show, TestLimits(), options);
  ASSERT_TRUE(cert) << cert.error().message;
  EXPECT_EQ(cert->trajectories_hash, TrajectoriesHash(show));
  EXPECT_EQ(cert->method, "test polynomials");
  EXPECT_NEAR(cert->min_envelope_distance.value, 0.4 / kRxy, kValueTolerance);
  EXPECT_TRUE(cert->passed);
  EXPECT_TRUE(cert->Validate());
}

}  // namespace
}  // namespace swan::safety
