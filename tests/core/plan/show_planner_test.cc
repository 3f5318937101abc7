#include "core/plan/show_planner.h"

#include <gtest/gtest.h>
#include <tbb/global_control.h>

#include <algorithm>
#include <cmath>

#include "core/plan/synthetic_tracks.h"

namespace swan::plan {
namespace {

// Jumps of position, velocity and acceleration at piece boundaries (power-basis round-off only).
constexpr double kC2Tolerance = 1e-6;
// Relative slack on sampled speed and acceleration against the final limits.
constexpr double kLimitTolerance = 1e-3;
constexpr double kPositionTolerance = 1e-6;

SyntheticTracksOptions SmallRing() {
  SyntheticTracksOptions o;
  o.points = 40;
  o.frames = 40;
  o.width_px = 320;
  o.height_px = 180;
  o.radius_px = 70.0;
  o.turn_per_frame_rad = 0.02;
  o.gap_fraction = 0.25;
  o.late_fraction = 0.1;
  o.early_fraction = 0.1;
  o.seed = 9;
  return o;
}

class ShowPlannerTest : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    tracks_ = new TrackSet(MakeSyntheticTracks(SmallRing()));
    auto r = PlanShow(*tracks_, 60, PlanParams{});
    ASSERT_TRUE(r) << r.error().message;
    result_ = new PlanResult(std::move(*r));
  }
  static void TearDownTestSuite() {
    delete result_;
    delete tracks_;
  }
  static TrackSet* tracks_;
  static PlanResult* result_;
};
TrackSet* ShowPlannerTest::tracks_ = nullptr;
PlanResult* ShowPlannerTest::result_ = nullptr;

TEST_F(ShowPlannerTest, EveryTrajectoryIsC2AtEveryBoundary) {
  const Show& show = result_->plan.show;
  ASSERT_EQ(show.DroneCount(), 60);
  EXPECT_EQ(show.Degree(), 5);
  for (int d = 0; d < show.DroneCount(); ++d) {
    const auto& path = show.drones[static_cast<std::size_t>(d)].path;
    EXPECT_NEAR(path.StartTime(), 0.0, 1e-12);
    EXPECT_NEAR(path.EndTime(), show.duration_s, 1e-9);
    for (int k = 0; k <= 2; ++k) {
      EXPECT_LT(path.MaxJump(k), kC2Tolerance) << "drone " << d << " derivative " << k;
    }
  }
}

TEST_F(ShowPlannerTest, EveryDroneStaysInsideTheFlightVolumeWithNoGeofenceWarning) {
  // Transitions across long gaps brake and glide (quintic.h) rather than swing out of the hall.
  const auto preset = FindVehiclePreset("crazyflie-sim");
  ASSERT_TRUE(preset);
  const Show& show = result_->plan.show;
  for (int d = 0; d < show.DroneCount(); ++d) {
    const auto& path = show.drones[static_cast<std::size_t>(d)].path;
    constexpr int kSamples = 4000;
    for (int k = 0; k <= kSamples; ++k) {
      const double t = show.duration_s * k / kSamples;
      const Eigen::Vector3d p = path.Evaluate(t);
      ASSERT_TRUE(preset->flight_volume_m.contains(p))
          << "drone " << d << " at t = " << t << ": " << p.transpose();
    }
  }
  for (const Diagnostic& diagnostic : result_->diagnostics) {
    EXPECT_NE(diagnostic.code, "plan.geofence") << diagnostic.message;
  }
}

TEST_F(ShowPlannerTest, SampledSpeedAndAccelerationStayWithinTheFinalLimits) {
  const auto preset = FindVehiclePreset("crazyflie-sim");
  ASSERT_TRUE(preset);
  const PlanParams params;
  const double v_max = params.final_speed_factor * preset->max_speed_mps * (1 + kLimitTolerance);
  const double a_max = params.final_accel_factor * preset->max_accel_mps2 * (1 + kLimitTolerance);
  const Show& show = result_->plan.show;
  double v_peak = 0.0;
  for (const auto& drone : show.drones) {
    constexpr int kSamples = 4000;
    for (int k = 0; k <= kSamples; ++k) {
      const double t = show.duration_s * k / kSamples;
      v_peak = std::max(v_peak, drone.path.Evaluate(t, 1).norm());
      ASSERT_LE(drone.path.Evaluate(t, 1).norm(), v_max) << "t " << t;
      ASSERT_LE(drone.path.Evaluate(t, 2).norm(), a_max) << "t " << t;
    }
  }
  EXPECT_GT(v_peak, 0.1);  // the drones do move
}

TEST_F(ShowPlannerTest, EverySegmentIsFlownByExactlyOneDrone) {
  const auto preset = FindVehiclePreset("crazyflie-sim");
  const auto formation = PreprocessTracks(*tracks_, *preset, PlanParams{});
  ASSERT_TRUE(formation);
  ASSERT_EQ(result_->segment_drone.size(), formation->segments.size());
  const double sigma = result_->summary.time_stretch;
  std::vector<std::vector<std::pair<double, double>>> spans(60);
  for (std::size_t i = 0; i < formation->segments.size(); ++i) {
    const int d = result_->segment_drone[i];
    ASSERT_GE(d, 0) << "segment " << i << " unflown";
    const auto& seg = formation->segments[i];
    spans[static_cast<std::size_t>(d)].emplace_back(seg.start_s, seg.end_s);
    for (double f : {0.0, 0.37, 1.0}) {
      const double t = seg.start_s + f * (seg.end_s - seg.start_s);
      const double show_t = result_->formation_start_s + sigma * t;
      const auto& drone = result_->plan.show.drones[static_cast<std::size_t>(d)];
      EXPECT_LT((drone.path.Evaluate(show_t) - formation->StateAt(static_cast<int>(i), t).p).norm(),
                kPositionTolerance);
      if (f > 0.0 && f < 1.0) {
        EXPECT_EQ(drone.PhaseAt(show_t), FlightPhase::kActive);
      }
    }
  }
  for (auto& s : spans) {
    std::sort(s.begin(), s.end());
    for (std::size_t k = 1; k < s.size(); ++k) EXPECT_LT(s[k - 1].second, s[k].first);
  }
  EXPECT_EQ(static_cast<int>(formation->segments.size()), result_->summary.segments_kept);
}

TEST_F(ShowPlannerTest, SpareDronesStayOnTheirPadsAllShow) {
  const auto& sum = result_->summary;
  ASSERT_LT(sum.drones_used, 60);
  const Show& show = result_->plan.show;
  for (int d = sum.drones_used; d < 60; ++d) {
    const auto& drone = show.drones[static_cast<std::size_t>(d)];
    EXPECT_NEAR(drone.pad_m.z(), 0.0, 1e-12);
    for (double f : {0.0, 0.3, 0.6, 1.0}) {
      const double t = f * show.duration_s;
      EXPECT_LT((drone.path.Evaluate(t) - drone.pad_m).norm(), 1e-12);
      EXPECT_EQ(drone.PhaseAt(t), FlightPhase::kGround);
      const Rgb c = drone.leds.ColourAt(t);
      EXPECT_EQ(c[0] + c[1] + c[2], 0);
    }
  }
  // Flying drones start and end on their pads, and pads are distinct.
  for (int d = 0; d < sum.drones_used; ++d) {
    const auto& drone = show.drones[static_cast<std::size_t>(d)];
    EXPECT_LT((drone.path.Evaluate(0.0) - drone.pad_m).norm(), 1e-9);
    EXPECT_LT((drone.path.Evaluate(show.duration_s) - drone.pad_m).norm(), 1e-9);
    for (int e = 0; e < d; ++e)
      EXPECT_GT((drone.pad_m - show.drones[static_cast<std::size_t>(e)].pad_m).norm(), 0.1);
  }
}

TEST_F(ShowPlannerTest, LedsShowTheTrackedColourOnSegmentsAndAreOffOnTheGround) {
  const auto preset = FindVehiclePreset("crazyflie-sim");
  const auto formation = PreprocessTracks(*tracks_, *preset, PlanParams{});
  ASSERT_TRUE(formation);
  for (std::size_t i = 0; i < formation->segments.size(); ++i) {
    const auto& seg = formation->segments[i];
    const double t = result_->formation_start_s +
                     result_->summary.time_stretch * 0.5 * (seg.start_s + seg.end_s);
    const Rgb c = result_->plan.show.drones[static_cast<std::size_t>(result_->segment_drone[i])]
                      .leds.ColourAt(t);
    // The synthetic colour of a slot is constant, so smoothing keeps it.
    for (std::size_t ch = 0; ch < 3; ++ch) EXPECT_NEAR(c[ch], seg.colours.front()[ch], 1);
  }
}

TEST_F(ShowPlannerTest, PlanningIsDeterministicWithAnyThreadCount) {
  std::string single;
  {
    tbb::global_control one(tbb::global_control::max_allowed_parallelism, 1);
    auto r = PlanShow(*tracks_, 60, PlanParams{});
    ASSERT_TRUE(r);
    single = TrajectoriesHash(r->plan.show);
  }
  EXPECT_EQ(single, TrajectoriesHash(result_->plan.show));
}

TEST(ShowPlannerScaleTest, TheLowPercentileNearestNeighbourDistanceEqualsTheSpacing) {
  const auto tracks = MakeSyntheticTracks(SmallRing());
  const auto preset = FindVehiclePreset("crazyflie-sim");
  const PlanParams params;
  const auto f = PreprocessTracks(tracks, *preset, params);
  ASSERT_TRUE(f) << f.error().message;
  // Brute-force nearest neighbours in world metres on the same time grid.
  std::vector<double> nn;
  const int spf = params.nn_samples_per_frame;
  for (int k = 0; k <= (tracks.frame_count - 1) * spf; ++k) {
    const double t = static_cast<double>(k) / spf * f->frame_duration_s;
    std::vector<Eigen::Vector3d> pts;
    for (int i = 0; i < static_cast<int>(f->segments.size()); ++i) {
      const auto& s = f->segments[static_cast<std::size_t>(i)];
      if (t >= s.start_s - 1e-12 && t <= s.end_s + 1e-12) pts.push_back(f->StateAt(i, t).p);
    }
    for (std::size_t a = 0; a < pts.size(); ++a) {
      double best = 1e300;
      for (std::size_t b = 0; b < pts.size(); ++b) {
        if (a != b) best = std::min(best, (pts[a] - pts[b]).norm());
      }
      if (pts.size() > 1) nn.push_back(best);
    }
  }
  std::sort(nn.begin(), nn.end());
  const auto rank =
      static_cast<std::size_t>(std::floor(params.nn_percentile / 100.0 * (nn.size() - 1)));
  EXPECT_NEAR(nn[rank], params.segment_spacing_factor * preset->base_distance_m, 1e-6);
  // Segments respect the buffered limits.
  for (int i = 0; i < static_cast<int>(f->segments.size()); ++i) {
    const auto& s = f->segments[static_cast<std::size_t>(i)];
    for (int k = 0; k <= 50; ++k) {
      const State3 st = f->StateAt(i, s.start_s + (s.end_s - s.start_s) * k / 50.0);
      EXPECT_LE(st.v.norm(),
                params.segment_speed_factor * preset->max_speed_mps * (1 + kLimitTolerance));
      EXPECT_LE(st.a.norm(),
                params.segment_accel_factor * preset->max_accel_mps2 * (1 + kLimitTolerance));
    }
  }
  // Vertical plane of the preset: image up is +z, the image bottom at the preset's altitude.
  double z_min = 1e300;
  for (int i = 0; i < static_cast<int>(f->segments.size()); ++i) {
    z_min = std::min(z_min, f->StateAt(i, f->segments[static_cast<std::size_t>(i)].start_s).p.z());
    EXPECT_NEAR(f->StateAt(i, 0.0).p.y(), preset->plane_offset_m, 1e-12);
  }
  EXPECT_GE(z_min, preset->bottom_altitude_m - 1e-9);
}

TEST(ShowPlannerScaleTest, AFormationTooLargeForTheFlightVolumeFailsSayingHowManyDronesFit) {
  auto o = SmallRing();
  o.points = 600;
  o.radius_px = 80.0;
  const auto tracks = MakeSyntheticTracks(o);
  PlanParams params;
  params.vehicle_preset = "crazyflie-indoor";
  int drones_that_fit = -1;
  const auto r = PlanShow(tracks, 600, params, {}, &drones_that_fit);
  ASSERT_FALSE(r);
  EXPECT_EQ(r.error().code, ErrorCode::kInfeasible);
  EXPECT_NE(r.error().message.find("drones would fit"), std::string::npos) << r.error().message;
  // The count the plan stage asks the tracker for instead, and the one the message names.
  EXPECT_GT(drones_that_fit, 0);
  EXPECT_LT(drones_that_fit, 600);
  EXPECT_NE(r.error().message.find("about " + std::to_string(drones_that_fit) + " drones"),
            std::string::npos)
      << r.error().message;
}

TEST(ShowPlannerScaleTest, AShortFleetIsPlannedWithTheDeficitReported) {
  const auto tracks = MakeSyntheticTracks(SmallRing());
  const auto r = PlanShow(tracks, 10, PlanParams{});
  ASSERT_TRUE(r) << r.error().message;
  EXPECT_GT(r->summary.drone_deficit, 0);
  EXPECT_EQ(r->plan.show.DroneCount(), 10 + r->summary.drone_deficit);
  EXPECT_EQ(r->plan.required_extra_drones, r->summary.drone_deficit);
  ASSERT_FALSE(r->diagnostics.empty());
  EXPECT_EQ(r->diagnostics.front().code, "plan.drone-deficit");
  EXPECT_EQ(NextTrackerPointBudget(40, r->summary.drone_deficit), 40 - r->summary.drone_deficit);
}

}  // namespace
}  // namespace swan::plan
