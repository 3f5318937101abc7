#include "core/plan/show_planner.h"

#include <gtest/gtest.h>
#include <tbb/global_control.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <string>

#include "core/plan/synthetic_tracks.h"

namespace swan::plan {
namespace {

// Jumps of position, velocity and acceleration at piece boundaries (power-basis round-off only).
constexpr double kC2Tolerance = 1e-6;
// Relative slack on sampled speed and acceleration against the final limits.
constexpr double kLimitTolerance = 1e-3;
constexpr double kPositionTolerance = 1e-6;
// Between two video frames a drone flies the quintic Hermite interpolant of the warped
// formation's states at both frames, not the composition itself.
constexpr double kWarpInterpolationTolerance = 1e-3;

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
                f == 0.37 ? kWarpInterpolationTolerance : kPositionTolerance);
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

TEST(ShowPlannerScaleTest, TheMedianNearestNeighbourDistanceMeetsTheTargetSpacing) {
  const auto tracks = MakeSyntheticTracks(SmallRing());
  const auto preset = FindVehiclePreset("crazyflie-sim");
  const PlanParams params;
  const auto f = PreprocessTracks(tracks, *preset, params);
  ASSERT_TRUE(f) << f.error().message;
  EXPECT_DOUBLE_EQ(f->target_spacing_m, preset->formation_spacing_m);
  EXPECT_FALSE(f->scale_set_by_volume);
  // Brute-force nearest neighbours in world metres on the same frame grid.
  std::vector<double> nn;
  const int spf = params.nn_samples_per_frame;
  for (int k = 0; k <= (tracks.frame_count - 1) * spf; ++k) {
    const double t = f->TimeOfFrame(static_cast<double>(k) / spf);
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
  // The separation of close pairs moves a few points after the scale is set.
  constexpr double kMedianTolerance = 0.03;
  EXPECT_NEAR(nn[nn.size() / 2], preset->formation_spacing_m,
              kMedianTolerance * preset->formation_spacing_m);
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
  const int needed = 10 + r->summary.drone_deficit;
  const int next = NextTrackerPointBudget(40, 10, needed);
  EXPECT_LT(next, 40);
  EXPECT_EQ(next, static_cast<int>(std::floor(40 * kFleetFillTarget * 10 / needed)));
}

TEST(ShowPlannerFleetTest, TheFleetLoopRaisesThePointBudgetWhenDronesAreSpare) {
  // 300 of 500 drones fly at the peak: track about 500 / 300 x as many points.
  EXPECT_EQ(NextTrackerPointBudget(500, 500, 300),
            static_cast<int>(std::ceil(500 * kFleetFillTarget * 500 / 300.0)));
  // A deficit lowers it, by at least one point; a nearly full fleet keeps it.
  EXPECT_EQ(NextTrackerPointBudget(500, 500, 501), 486);
  EXPECT_EQ(NextTrackerPointBudget(500, 500, 480), 500);
  EXPECT_EQ(NextTrackerPointBudget(1, 500, 900), 1);
}

TEST_F(ShowPlannerTest, ThePlanStoresWhichVideoFrameTheFormationDepicts) {
  const ShowPlan& plan = result_->plan;
  ASSERT_FALSE(plan.time_map.empty());
  for (std::size_t i = 1; i < plan.time_map.size(); ++i) {
    EXPECT_GT(plan.time_map[i].show_s, plan.time_map[i - 1].show_s);
    EXPECT_EQ(plan.time_map[i].video_frame, plan.time_map[i - 1].video_frame + 1.0);
  }
  EXPECT_NEAR(plan.time_map.front().show_s, result_->formation_start_s, 1e-9);
  EXPECT_NEAR(plan.time_map.back().show_s - plan.time_map.front().show_s,
              result_->summary.formation_duration_s, 1e-9);
  // Takeoff holds the first frame, landing the last.
  EXPECT_EQ(plan.VideoFrameAt(0.0), plan.time_map.front().video_frame);
  EXPECT_EQ(plan.VideoFrameAt(plan.show.duration_s), plan.time_map.back().video_frame);
  const double mid = 0.5 * (plan.time_map[3].show_s + plan.time_map[4].show_s);
  EXPECT_NEAR(plan.VideoFrameAt(mid), plan.time_map[3].video_frame + 0.5, 1e-9);
  // The inverse map, as the window uses it for warnings at video times.
  EXPECT_NEAR(TimeMapShowTimeOf(plan.time_map, plan.time_map[3].video_frame + 0.5), mid, 1e-9);
  EXPECT_EQ(TimeMapShowTimeOf(plan.time_map, -5.0), plan.time_map.front().show_s);
}

TEST_F(ShowPlannerTest, TheSummarySaysWhatSetTheTempo) {
  // The small ring turns slowly: it plays at the clip's own pace.
  const PlanSummary& s = result_->summary;
  EXPECT_EQ(s.tempo_set_by, "clip pace");
  EXPECT_NEAR(s.formation_duration_s, s.time_stretch * s.clip_duration_s, 1e-6);
  EXPECT_EQ(s.scale_set_by, "spacing");
  EXPECT_GT(s.tempo_bound_s, 0.0);
  EXPECT_NEAR(s.tempo_ratio, s.formation_duration_s / s.tempo_bound_s, 1e-9);
}

// A ring that turns fast enough (a rim speed of about 3 m/s at the target spacing) that the speed
// limit, not the clip, sets the pace.
SyntheticTracksOptions FastRing() {
  auto o = SmallRing();
  o.turn_per_frame_rad = 0.2;
  return o;
}

TEST(ShowPlannerTempoTest, AFastFormationPlaysWithinOneAndAHalfTimesItsTempoBound) {
  const auto tracks = MakeSyntheticTracks(FastRing());
  const auto r = PlanShow(tracks, 60, PlanParams{});
  ASSERT_TRUE(r) << r.error().message;
  const PlanSummary& s = r->summary;
  EXPECT_NE(s.tempo_set_by, "clip pace");
  EXPECT_GT(s.formation_duration_s, 2.0 * s.clip_duration_s);
  EXPECT_GT(s.tempo_ratio, 0.0);
  EXPECT_LE(s.tempo_ratio, 1.5);
  EXPECT_GT(s.tempo_slowest_slowdown, 2.0);
}

// The index of a segment that covers frames [from, to].
int SegmentCovering(const TrackSet& tracks, int from, int to) {
  for (int i = 0; i < static_cast<int>(tracks.segments.size()); ++i) {
    const auto& s = tracks.segments[static_cast<std::size_t>(i)];
    if (s.start_frame <= from && s.EndFrame() > to) return i;
  }
  return -1;
}

TEST(ShowPlannerTempoTest, ATrackingGlitchDoesNotSetThePace) {
  const auto clean = MakeSyntheticTracks(SmallRing());
  TrackSet glitchy = clean;
  const int seg = SegmentCovering(glitchy, 10, 30);
  ASSERT_GE(seg, 0);
  // From frame 20 on the point is 40 px off (about two spacings): a jump its neighbours do not
  // make, as when a tracker slips onto another limb.
  auto& s = glitchy.segments[static_cast<std::size_t>(seg)];
  for (int f = 20; f < s.EndFrame(); ++f) {
    s.positions_px[static_cast<std::size_t>(f - s.start_frame)] += Eigen::Vector2f(40.0f, 0.0f);
  }
  const auto preset = FindVehiclePreset("crazyflie-sim");
  PlanParams params;
  const auto f_clean = PreprocessTracks(clean, *preset, params);
  const auto f_glitch = PreprocessTracks(glitchy, *preset, params);
  params.glitch_spacing_factor = 0.0;  // detection off
  const auto f_blind = PreprocessTracks(glitchy, *preset, params);
  ASSERT_TRUE(f_clean && f_glitch && f_blind);
  EXPECT_EQ(f_clean->glitches.glitches, 0);
  EXPECT_EQ(f_glitch->glitches.glitches, 1);
  EXPECT_EQ(f_glitch->glitches.segments_cut, 1);
  EXPECT_EQ(f_glitch->glitches.pieces_dropped, 0);
  // Counted, cut, and the pace is nearly the clean formation's (the slipped point now sits on a
  // neighbour, and separating the two costs a little: 2.80 s against 2.44 s when measured);
  // left in, the jump slows the whole formation (10.4 s).
  constexpr double kCutPaceTolerance = 0.2;
  EXPECT_LE(f_glitch->duration_s, (1.0 + kCutPaceTolerance) * f_clean->duration_s);
  EXPECT_GT(f_blind->duration_s, 3.0 * f_clean->duration_s);
}

TEST(ShowPlannerScaleTest, ClosePairsArePushedApartBeforeTheSafetyFilter) {
  TrackSet tracks = MakeSyntheticTracks(SmallRing());
  const int seg = SegmentCovering(tracks, 0, 39);
  ASSERT_GE(seg, 0);
  // A twin 1 px beside a point for its whole life.
  TrackSegment twin = tracks.segments[static_cast<std::size_t>(seg)];
  for (auto& p : twin.positions_px) p.x() += 1.0f;
  twin.slot = -1;
  tracks.segments.push_back(twin);
  const auto preset = FindVehiclePreset("crazyflie-sim");
  const PlanParams params;
  const auto f = PreprocessTracks(tracks, *preset, params);
  ASSERT_TRUE(f) << f.error().message;
  EXPECT_GE(f->separation.close_pairs_before, 40);  // the twin pair at each of its 40 frames
  EXPECT_LE(f->separation.close_pairs_after, f->separation.close_pairs_before / 10);
  // The separation ellipse's horizontal semi-axis: 2/3 of the 0.5 m spacing.
  const double separation_m = params.close_pair_fraction * preset->formation_spacing_m;
  int a = -1;
  int b = -1;
  for (int i = 0; i < static_cast<int>(f->segments.size()); ++i) {
    const int track = f->segments[static_cast<std::size_t>(i)].track_index;
    if (track == seg) a = i;
    if (track == static_cast<int>(tracks.segments.size()) - 1) b = i;
  }
  ASSERT_GE(a, 0);
  ASSERT_GE(b, 0);
  // Where both are steady (the refit's light smoothing gives back a few percent).
  constexpr double kSeparationTolerance = 0.1;
  for (double frame : {10.0, 20.0, 30.0}) {
    const double t = f->TimeOfFrame(frame);
    EXPECT_GE((f->StateAt(a, t).p - f->StateAt(b, t).p).norm(),
              (1.0 - kSeparationTolerance) * separation_m)
        << "frame " << frame;
  }
}

TEST(ShowPlannerScaleTest, ATargetSpacingBelowTheEnvelopeIsRefused) {
  auto params = PlanParamTable().FromJson({{"target_spacing_m", 0.2}});
  ASSERT_FALSE(params);
  EXPECT_EQ(params.error().code, ErrorCode::kInvalidParams);
  EXPECT_NE(params.error().message.find("plan.target_spacing_m = 0.200"), std::string::npos)
      << params.error().message;
  EXPECT_NE(params.error().message.find("at least 0.338 m"), std::string::npos)
      << params.error().message;
  EXPECT_TRUE(PlanParamTable().FromJson({{"target_spacing_m", 0.34}}));
}

TEST(ShowPlannerScaleTest, ProjectFilesWithTheRetiredSpacingParametersStillLoad) {
  const auto& schema = PlanParamTable().Schema();
  auto normal = schema.Normalize({{"nn_percentile", 0.5}, {"segment_spacing_factor", 2.5}},
                                 "project.json: stages.plan.params");
  ASSERT_TRUE(normal) << normal.error().message;
  EXPECT_FALSE(normal->contains("nn_percentile"));
  EXPECT_FALSE(normal->contains("segment_spacing_factor"));
  // Set on the command line, they say what replaced them.
  auto flag = schema.ParseText("segment-spacing-factor", "2.5");
  ASSERT_FALSE(flag);
  EXPECT_NE(flag.error().message.find("plan.target_spacing_m"), std::string::npos);
}

TEST(ShowPlannerTempoTest, AnImpossibleMaximumDurationFailsWithTheShortestAchievable) {
  const auto tracks = MakeSyntheticTracks(SmallRing());
  const auto free_plan = PlanShow(tracks, 60, PlanParams{});
  ASSERT_TRUE(free_plan);
  PlanParams params;
  params.max_show_duration_s = 0.5 * free_plan->summary.show_duration_s;
  const auto r = PlanShow(tracks, 60, params);
  ASSERT_FALSE(r);
  EXPECT_EQ(r.error().code, ErrorCode::kInfeasible);
  char shortest[32];
  std::snprintf(shortest, sizeof shortest, "%.2f s", free_plan->summary.show_duration_s);
  EXPECT_NE(
      r.error().message.find(std::string("the shortest show these limits allow is ") + shortest),
      std::string::npos)
      << r.error().message;
  params.max_show_duration_s = free_plan->summary.show_duration_s + 1.0;
  EXPECT_TRUE(PlanShow(tracks, 60, params));
}

}  // namespace
}  // namespace swan::plan
