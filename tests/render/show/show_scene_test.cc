#include "render/show/show_scene.h"

#include <gtest/gtest.h>
#include <tbb/global_control.h>

#include <string>

#include "tests/data/synthetic_show.h"

namespace swan::render {
namespace {

constexpr float kExactColour = 1e-6F;

DroneTrack TrackWith(const std::vector<PhaseSpan>& phases, const std::vector<LedKeyframe>& leds) {
  DroneTrack track;
  track.path = PiecewisePolynomial::Constant(Eigen::Vector3d(1.0, 2.0, 3.0), 0.0, 10.0, 3);
  track.phases = phases;
  track.leds.keyframes = leds;
  return track;
}

TEST(DroneStyle, NamesRoundTripAndAnUnknownNameListsTheValidOnes) {
  for (DroneStyle s : {DroneStyle::kLit, DroneStyle::kLitAndDark, DroneStyle::kAllocation}) {
    auto parsed = ParseDroneStyle(DroneStyleName(s));
    ASSERT_TRUE(parsed);
    EXPECT_EQ(*parsed, s);
  }
  auto bad = ParseDroneStyle("disco");
  ASSERT_FALSE(bad);
  EXPECT_EQ(bad.error().code, ErrorCode::kInvalidArgument);
  EXPECT_NE(bad.error().message.find("lit, lit-and-dark, allocation"), std::string::npos);
}

TEST(ShowRenderOptions, ValidateNamesTheFieldThatIsOutOfRange) {
  EXPECT_TRUE(ShowRenderOptions{}.Validate());
  ShowRenderOptions options;
  options.drone_radius_m = 0.0;
  auto bad = options.Validate();
  ASSERT_FALSE(bad);
  EXPECT_EQ(bad.error().code, ErrorCode::kInvalidParams);
  EXPECT_NE(bad.error().message.find("drone_radius_m"), std::string::npos);
  options = {};
  options.trail_samples = 1;
  EXPECT_NE(options.Validate().error().message.find("trail_samples"), std::string::npos);
  options = {};
  options.volume = Bounds{Eigen::Vector3d(1, 0, 0), Eigen::Vector3d(0, 1, 1)};
  EXPECT_NE(options.Validate().error().message.find("volume"), std::string::npos);
}

TEST(DroneLookAt, LitShowsOnlyDronesWhoseLedsAreOnInTheirLedColour) {
  const DroneTrack on = TrackWith({}, {{0.0, {255, 0, 51}}});
  const DroneTrack off = TrackWith({}, {});
  const DroneTrack black = TrackWith({}, {{0.0, {0, 0, 0}}});
  auto look = DroneLookAt(on, 1.0, DroneStyle::kLit);
  ASSERT_TRUE(look);
  EXPECT_TRUE(look->glows);
  EXPECT_TRUE(look->colour.isApprox(Eigen::Vector3f(1.0F, 0.0F, 0.2F), kExactColour));
  EXPECT_FALSE(DroneLookAt(off, 1.0, DroneStyle::kLit));
  EXPECT_FALSE(DroneLookAt(black, 1.0, DroneStyle::kLit));
}

TEST(DroneLookAt, LitAndDarkDrawsDronesWithLedsOffAsDarkBodiesWithoutGlow) {
  auto look = DroneLookAt(TrackWith({}, {}), 1.0, DroneStyle::kLitAndDark);
  ASSERT_TRUE(look);
  EXPECT_FALSE(look->glows);
  EXPECT_LT(look->colour.maxCoeff(), 0.3F);
  auto lit = DroneLookAt(TrackWith({}, {{0.0, {0, 255, 0}}}), 1.0, DroneStyle::kLitAndDark);
  ASSERT_TRUE(lit);
  EXPECT_TRUE(lit->glows);
}

TEST(DroneLookAt, AllocationTintsEveryDroneByItsRole) {
  const DroneTrack track = TrackWith({{1.0, 2.0, FlightPhase::kTakeoff},
                                      {2.0, 4.0, FlightPhase::kActive},
                                      {4.0, 5.0, FlightPhase::kTransition},
                                      {5.0, 6.0, FlightPhase::kActive},
                                      {6.0, 7.0, FlightPhase::kLanding}},
                                     {{0.0, {0, 0, 0}},
                                      {2.0, {0, 0, 0}},
                                      {2.0, {0, 0, 255}},
                                      {5.0, {0, 0, 255}},
                                      {5.0, {0, 0, 0}}});
  const auto at = [&](double t) {
    auto look = DroneLookAt(track, t, DroneStyle::kAllocation);
    EXPECT_TRUE(look) << t;
    EXPECT_TRUE(look->glows) << t;
    return look->colour;
  };
  const Eigen::Vector3f idle = at(0.5);  // on the ground, LEDs off
  EXPECT_NEAR(idle.x(), idle.y(), 0.05F);
  EXPECT_GT(idle.minCoeff(), 0.2F);
  EXPECT_LT(idle.maxCoeff(), 0.5F);
  const Eigen::Vector3f takeoff = at(1.5);  // newly allocated
  EXPECT_GT(takeoff.y(), 0.9F);
  EXPECT_LT(takeoff.x(), 0.5F);
  EXPECT_TRUE(at(3.0).isApprox(Eigen::Vector3f(0, 0, 1), kExactColour));  // active, lit
  EXPECT_GT(at(4.5).minCoeff(), 0.9F);                                    // reassigned: white
  EXPECT_TRUE(at(5.5).isApprox(idle, kExactColour));  // active with LEDs off: idle grey
  EXPECT_TRUE(at(6.5).isApprox(idle, kExactColour));  // landing
}

TEST(DroneInstancesAt, PutsDarkBodiesFirstThenGlowingDronesEachInDroneOrder) {
  const Show show = testing::SyntheticShowPlan().show;
  ShowRenderOptions options;
  options.drone_style = DroneStyle::kLitAndDark;
  const double t = testing::kFixtureFormationTimeS;
  const auto instances = DroneInstancesAt(show, t, options);
  ASSERT_EQ(instances.size(), show.drones.size());
  bool seen_glowing = false;
  int previous = -1;
  int dark = 0;
  for (const auto& d : instances) {
    if (d.glows && !seen_glowing) previous = -1;
    EXPECT_FALSE(seen_glowing && !d.glows) << "a dark body after a glowing drone";
    seen_glowing = seen_glowing || d.glows;
    dark += d.glows ? 0 : 1;
    EXPECT_GT(d.drone, previous);
    previous = d.drone;
    const Eigen::Vector3f expected = show.drones[d.drone].path.Evaluate(t).cast<float>();
    EXPECT_TRUE(d.position.isApprox(expected)) << d.drone;
  }
  EXPECT_GT(dark, 5) << "the fixture has spares and blinkers with LEDs off";
  EXPECT_GT(static_cast<int>(instances.size()) - dark, 80);

  options.drone_style = DroneStyle::kLit;
  EXPECT_EQ(DroneInstancesAt(show, t, options).size(), instances.size() - dark);
}

TEST(DroneInstancesAt, DoesNotDependOnTheNumberOfThreads) {
  const Show show = testing::SyntheticShowPlan().show;
  const ShowRenderOptions options;
  const auto parallel = DroneInstancesAt(show, 10.0, options);
  std::vector<DroneInstance> serial;
  {
    tbb::global_control one(tbb::global_control::max_allowed_parallelism, 1);
    serial = DroneInstancesAt(show, 10.0, options);
  }
  ASSERT_EQ(parallel.size(), serial.size());
  for (std::size_t i = 0; i < serial.size(); ++i) {
    EXPECT_EQ(parallel[i].drone, serial[i].drone);
    EXPECT_EQ(parallel[i].position, serial[i].position);
    EXPECT_EQ(parallel[i].colour, serial[i].colour);
  }
}

TEST(ShowBounds, ContainsEveryPadAndEveryDronePositionAndReachesTheGround) {
  const Show show = testing::SyntheticShowPlan().show;
  const Bounds box = ShowBounds(show);
  ASSERT_TRUE(box.IsValid());
  EXPECT_LE(box.min.z(), 0.0);
  // Sampling at piece ends and interior points: the cubic pieces' extrema lie within ~1 mm.
  constexpr double kSlackM = 1e-3;
  Bounds grown = box;
  grown.min -= Eigen::Vector3d::Constant(kSlackM);
  grown.max += Eigen::Vector3d::Constant(kSlackM);
  for (const DroneTrack& drone : show.drones) {
    EXPECT_TRUE(grown.Contains(drone.pad_m));
    for (double t = 0.0; t <= show.duration_s; t += 0.05) {
      ASSERT_TRUE(grown.Contains(drone.path.Evaluate(t))) << t;
    }
  }
  EXPECT_TRUE(ShowBounds(Show{}).IsValid());
}

TEST(TrailSegmentsAt, FadesFromTransparentAtTheOldestSampleToOpaqueNow) {
  const Show show = testing::SyntheticShowPlan().show;
  ShowRenderOptions options;
  EXPECT_TRUE(TrailSegmentsAt(show, 12.0, options).empty());
  options.trail_s = 2.0;
  options.trail_samples = 5;
  const auto trail = TrailSegmentsAt(show, 12.0, options);
  ASSERT_FALSE(trail.empty());
  ASSERT_EQ(trail.size() % 2, 0U);
  float max_alpha = 0.0F;
  for (std::size_t i = 0; i < trail.size(); i += 2) {
    EXPECT_LT(trail[i].rgba.w(), trail[i + 1].rgba.w());
    EXPECT_GE(trail[i].rgba.w(), 0.0F);
    max_alpha = std::max(max_alpha, trail[i + 1].rgba.w());
  }
  EXPECT_GT(max_alpha, 0.5F);
  // A drone that stays lit the whole window contributes trail_samples - 1 segments.
  EXPECT_LE(trail.size(), show.drones.size() * 2 * (options.trail_samples - 1));
  EXPECT_GT(trail.size(), show.drones.size());
}

}  // namespace
}  // namespace swan::render
