#include "core/model/show.h"

#include <gtest/gtest.h>

#include <limits>
#include <nlohmann/json.hpp>

#include "core/common/atomic_file.h"
#include "core/common/npy.h"
#include "core/model/safe_show.h"
#include "core/model/show_plan.h"
#include "tests/core/model/model_test_util.h"
#include "tests/support/temp_dir.h"

namespace swan {
namespace {

namespace fs = std::filesystem;

constexpr int kDegree = 5;
constexpr double kDurationS = 12.0;

// Drone d has d + 1 pieces, d LED keyframes and min(d, 2) phase spans; values are arbitrary but
// distinct, so that a mix-up of drones or offsets shows.
DroneTrack TestDrone(int d) {
  std::vector<double> breakpoints;
  for (int i = 0; i <= d + 1; ++i) breakpoints.push_back(kDurationS * i / (d + 1));
  std::vector<double> coefficients;
  const int coefficient_count = (d + 1) * 3 * (kDegree + 1);
  coefficients.reserve(static_cast<std::size_t>(coefficient_count));
  for (int i = 0; i < coefficient_count; ++i) {
    coefficients.push_back(0.001 * (i + 1) * (d + 1) - 0.37 * (i % 3));
  }
  DroneTrack drone;
  drone.path = PiecewisePolynomial(kDegree, breakpoints, coefficients);
  for (int k = 0; k < d; ++k) {
    drone.leds.keyframes.push_back(
        {1.5 * k, {static_cast<std::uint8_t>(40 * k + d), static_cast<std::uint8_t>(200 - d), 7}});
  }
  if (d >= 1) drone.phases.push_back({0.0, 2.0, FlightPhase::kTakeoff});
  if (d >= 2) drone.phases.push_back({2.0, 10.0 + d * 0.1, FlightPhase::kActive});
  drone.pad_m = Eigen::Vector3d(0.5 * d, -1.0, 0.0);
  return drone;
}

Show TestShow(int drone_count = 4) {
  Show show;
  for (int d = 0; d < drone_count; ++d) show.drones.push_back(TestDrone(d));
  show.duration_s = kDurationS;
  show.vehicle_preset = "crazyflie-indoor";
  show.plane = ShowPlane::kHorizontal;
  return show;
}

ShowPlan TestPlan() {
  ShowPlan plan;
  plan.show = TestShow();
  plan.metres_per_pixel = 0.0125;
  plan.image_to_world << 0.0125, 0.0, -0.4, 0.0, -0.0125, 0.3, 0.0, 0.0, 1.0;
  plan.required_extra_drones = 3;
  return plan;
}

SafeShow TestSafeShow() {
  SafeShow safe;
  safe.show = TestShow();
  safe.control_rate_hz = 8.0;
  return safe;
}

void ExpectSameShows(const Show& a, const Show& b) {
  EXPECT_EQ(a.duration_s, b.duration_s);
  EXPECT_EQ(a.vehicle_preset, b.vehicle_preset);
  EXPECT_EQ(a.plane, b.plane);
  ASSERT_EQ(a.DroneCount(), b.DroneCount());
  for (std::size_t d = 0; d < a.drones.size(); ++d) {
    const DroneTrack& x = a.drones[d];
    const DroneTrack& y = b.drones[d];
    EXPECT_EQ(x.path.Degree(), y.path.Degree()) << "drone " << d;
    EXPECT_TRUE(std::ranges::equal(x.path.Breakpoints(), y.path.Breakpoints())) << "drone " << d;
    EXPECT_TRUE(std::ranges::equal(x.path.Coefficients(), y.path.Coefficients())) << "drone " << d;
    ASSERT_EQ(x.leds.keyframes.size(), y.leds.keyframes.size()) << "drone " << d;
    for (std::size_t k = 0; k < x.leds.keyframes.size(); ++k) {
      EXPECT_EQ(x.leds.keyframes[k].time_s, y.leds.keyframes[k].time_s);
      EXPECT_EQ(x.leds.keyframes[k].rgb, y.leds.keyframes[k].rgb);
    }
    ASSERT_EQ(x.phases.size(), y.phases.size()) << "drone " << d;
    for (std::size_t q = 0; q < x.phases.size(); ++q) {
      EXPECT_EQ(x.phases[q].begin_s, y.phases[q].begin_s);
      EXPECT_EQ(x.phases[q].end_s, y.phases[q].end_s);
      EXPECT_EQ(x.phases[q].phase, y.phases[q].phase);
    }
    EXPECT_EQ(x.pad_m, y.pad_m) << "drone " << d;
  }
}

TEST(Show, ValidateRejectsMixedDegreesAndBadDurations) {
  EXPECT_TRUE(TestShow().Validate());
  Show mixed = TestShow();
  mixed.drones[2].path = PiecewisePolynomial::Constant(Eigen::Vector3d::Zero(), 0.0, 1.0, 3);
  auto result = mixed.Validate();
  ASSERT_FALSE(result);
  EXPECT_NE(result.error().message.find("drone 2"), std::string::npos) << result.error().message;
  Show negative = TestShow();
  negative.duration_s = -1.0;
  EXPECT_FALSE(negative.Validate());
  EXPECT_EQ(Show().Degree(), -1);
}

TEST(Show, HashesTrajectoriesBitExactly) {
  const Show show = TestShow();
  EXPECT_EQ(TrajectoriesHash(show), TrajectoriesHash(TestShow()));
  EXPECT_EQ(TrajectoriesHash(show).size(), 32U);
  Show moved = TestShow();
  std::vector<double> coefficients(moved.drones[1].path.Coefficients().begin(),
                                   moved.drones[1].path.Coefficients().end());
  ASSERT_GT(coefficients.size(), 4U);
  coefficients[4] = std::nextafter(coefficients[4], 1.0);
  moved.drones[1].path = PiecewisePolynomial(
      kDegree,
      {moved.drones[1].path.Breakpoints().begin(), moved.drones[1].path.Breakpoints().end()},
      coefficients);
  EXPECT_NE(TrajectoriesHash(show), TrajectoriesHash(moved));
  Show recoloured = TestShow();
  recoloured.drones[1].leds.keyframes.clear();
  EXPECT_EQ(TrajectoriesHash(show), TrajectoriesHash(recoloured));
}

TEST(ShowPlan, RoundTripsThroughItsArtifactDirectory) {
  testing::TempDir dir;
  const ShowPlan plan = TestPlan();
  ASSERT_TRUE(SaveShowPlan(plan, dir.Path()));
  auto coefficients = ReadNpy<double>(dir / "coefficients.npy");
  ASSERT_TRUE(coefficients);
  EXPECT_EQ(coefficients->shape, (std::vector<std::int64_t>{1 + 2 + 3 + 4, 3, kDegree + 1}));
  auto loaded = LoadShowPlan(dir.Path());
  ASSERT_TRUE(loaded) << loaded.error().message;
  ExpectSameShows(loaded->show, plan.show);
  EXPECT_EQ(loaded->metres_per_pixel, plan.metres_per_pixel);
  EXPECT_EQ(loaded->image_to_world, plan.image_to_world);
  EXPECT_EQ(loaded->required_extra_drones, plan.required_extra_drones);
  EXPECT_EQ(TrajectoriesHash(loaded->show), TrajectoriesHash(plan.show));
}

TEST(SafeShow, RoundTripsThroughItsArtifactDirectory) {
  testing::TempDir dir;
  const SafeShow safe = TestSafeShow();
  ASSERT_TRUE(SaveSafeShow(safe, dir.Path()));
  auto loaded = LoadSafeShow(dir.Path());
  ASSERT_TRUE(loaded) << loaded.error().message;
  ExpectSameShows(loaded->show, safe.show);
  EXPECT_EQ(loaded->control_rate_hz, safe.control_rate_hz);
}

TEST(SafeShow, RoundTripsAShowWithoutDrones) {
  testing::TempDir dir;
  SafeShow safe = TestSafeShow();
  safe.show.drones.clear();
  ASSERT_TRUE(SaveSafeShow(safe, dir.Path()));
  auto loaded = LoadSafeShow(dir.Path());
  ASSERT_TRUE(loaded) << loaded.error().message;
  ExpectSameShows(loaded->show, safe.show);
}

TEST(SafeShow, RefusesToSaveAnInvalidShow) {
  testing::TempDir dir;
  SafeShow safe = TestSafeShow();
  safe.control_rate_hz = 0.0;
  EXPECT_TRUE(testing::FailsWith(SaveSafeShow(safe, dir.Path()), ErrorCode::kInvalidArgument,
                                 "control rate"));
  safe = TestSafeShow();
  safe.show.drones[3].leds.keyframes[2].time_s = -1.0;
  EXPECT_TRUE(
      testing::FailsWith(SaveSafeShow(safe, dir.Path()), ErrorCode::kInvalidArgument, "drone 3"));
  EXPECT_FALSE(fs::exists(dir / "show.json"));
}

TEST(ShowPlan, RejectsATruncatedArrayNamingIt) {
  testing::TempDir dir;
  ASSERT_TRUE(SaveShowPlan(TestPlan(), dir.Path()));
  testing::TruncateFile(dir / "coefficients.npy", 0.8);
  EXPECT_TRUE(testing::IsCorruptNaming(LoadShowPlan(dir.Path()), "coefficients.npy"));
}

TEST(ShowPlan, RejectsCorruptMetadataNamingTheFile) {
  testing::TempDir dir;
  ASSERT_TRUE(SaveShowPlan(TestPlan(), dir.Path()));
  testing::TruncateFile(dir / "show.json", 0.6);
  EXPECT_TRUE(testing::IsCorruptNaming(LoadShowPlan(dir.Path()), "show.json"));

  ASSERT_TRUE(SaveShowPlan(TestPlan(), dir.Path()));
  auto meta = ReadFileToString(dir / "show.json");
  ASSERT_TRUE(meta);
  nlohmann::json json = nlohmann::json::parse(*meta);
  json["image_to_world"] = {{1.0, 0.0}, {0.0, 1.0}};
  ASSERT_TRUE(WriteFileAtomic(dir / "show.json", json.dump()));
  auto result = LoadShowPlan(dir.Path());
  EXPECT_TRUE(testing::IsCorruptNaming(result, "show.json"));
  EXPECT_TRUE(testing::IsCorruptNaming(result, "image_to_world"));
}

TEST(ShowPlan, RejectsASafeShowArtifact) {
  testing::TempDir dir;
  ASSERT_TRUE(SaveSafeShow(TestSafeShow(), dir.Path()));
  auto result = LoadShowPlan(dir.Path());
  EXPECT_TRUE(testing::IsCorruptNaming(result, "show.json"));
  EXPECT_TRUE(testing::IsCorruptNaming(result, "swan-safe-show"));
}

TEST(SafeShow, RejectsInconsistentArraysNamingTheFile) {
  testing::TempDir dir;
  const fs::path& d = dir.Path();
  ASSERT_TRUE(SaveSafeShow(TestSafeShow(), d));
  ASSERT_TRUE(
      WriteNpy(d / "breakpoint_offsets.npy", NpyArray<std::int64_t>{{5}, {0, 2, 5, 9, 13}}));
  EXPECT_TRUE(testing::IsCorruptNaming(LoadSafeShow(d), "breakpoint_offsets.npy"));

  ASSERT_TRUE(SaveSafeShow(TestSafeShow(), d));
  auto breakpoints = ReadNpy<double>(d / "breakpoints.npy");
  ASSERT_TRUE(breakpoints);
  std::swap(breakpoints->data[3], breakpoints->data[4]);
  ASSERT_TRUE(WriteNpy(d / "breakpoints.npy", *breakpoints));
  EXPECT_TRUE(testing::IsCorruptNaming(LoadSafeShow(d), "breakpoints.npy"));

  ASSERT_TRUE(SaveSafeShow(TestSafeShow(), d));
  auto kinds = ReadNpy<std::uint8_t>(d / "phase_kinds.npy");
  ASSERT_TRUE(kinds);
  kinds->data[0] = 9;
  ASSERT_TRUE(WriteNpy(d / "phase_kinds.npy", *kinds));
  EXPECT_TRUE(testing::IsCorruptNaming(LoadSafeShow(d), "phase_kinds.npy"));

  ASSERT_TRUE(SaveSafeShow(TestSafeShow(), d));
  auto led_times = ReadNpy<double>(d / "led_times.npy");
  ASSERT_TRUE(led_times);
  led_times->data[2] = -4.0;
  ASSERT_TRUE(WriteNpy(d / "led_times.npy", *led_times));
  EXPECT_TRUE(testing::IsCorruptNaming(LoadSafeShow(d), "led_times.npy"));

  ASSERT_TRUE(SaveSafeShow(TestSafeShow(), d));
  auto pads = ReadNpy<double>(d / "pads.npy");
  ASSERT_TRUE(pads);
  pads->data[1] = std::numeric_limits<double>::quiet_NaN();
  ASSERT_TRUE(WriteNpy(d / "pads.npy", *pads));
  EXPECT_TRUE(testing::IsCorruptNaming(LoadSafeShow(d), "pads.npy"));

  ASSERT_TRUE(SaveSafeShow(TestSafeShow(), d));
  ASSERT_TRUE(WriteNpy(d / "led_colours.npy", NpyArray<double>{{6, 3}, std::vector<double>(18)}));
  EXPECT_TRUE(testing::IsCorruptNaming(LoadSafeShow(d), "led_colours.npy"));

  ASSERT_TRUE(SaveSafeShow(TestSafeShow(), d));
  fs::remove(d / "phases.npy");
  EXPECT_TRUE(testing::FailsWith(LoadSafeShow(d), ErrorCode::kNotFound, "phases.npy"));
}

TEST(SafeShow, HonoursCancellation) {
  testing::TempDir dir;
  CancelToken token;
  token.Cancel();
  const Progress cancelled([](double, std::string_view) {}, token);
  EXPECT_TRUE(testing::FailsWith(SaveSafeShow(TestSafeShow(), dir.Path(), cancelled),
                                 ErrorCode::kCancelled, ""));
  ASSERT_TRUE(SaveSafeShow(TestSafeShow(), dir.Path()));
  EXPECT_TRUE(testing::FailsWith(LoadSafeShow(dir.Path(), cancelled), ErrorCode::kCancelled, ""));
}

}  // namespace
}  // namespace swan
