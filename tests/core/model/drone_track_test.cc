#include "core/model/drone_track.h"

#include <gtest/gtest.h>

#include <limits>

namespace swan {
namespace {

LedTrack RedToBlue() {
  return LedTrack{{{1.0, {255, 0, 0}}, {3.0, {0, 0, 255}}, {3.0, {0, 255, 0}}}};
}

TEST(LedTrack, InterpolatesLinearlyBetweenKeyframes) {
  const LedTrack leds = RedToBlue();
  EXPECT_EQ(leds.ColourAt(1.0), (Rgb{255, 0, 0}));
  EXPECT_EQ(leds.ColourAt(2.0), (Rgb{128, 0, 128}));
  EXPECT_EQ(leds.ColourAt(1.5), (Rgb{191, 0, 64}));
}

TEST(LedTrack, HoldsTheEndColoursOutsideItsKeyframes) {
  const LedTrack leds = RedToBlue();
  EXPECT_EQ(leds.ColourAt(-10.0), (Rgb{255, 0, 0}));
  EXPECT_EQ(leds.ColourAt(99.0), (Rgb{0, 255, 0}));
}

TEST(LedTrack, SwitchesInstantlyAtRepeatedKeyframeTimes) {
  const LedTrack leds = RedToBlue();
  EXPECT_EQ(leds.ColourAt(3.0), (Rgb{0, 255, 0}));
  EXPECT_EQ(leds.ColourAt(std::nextafter(3.0, 0.0)), (Rgb{0, 0, 255}));
}

TEST(LedTrack, IsOffWithoutKeyframes) { EXPECT_EQ(LedTrack().ColourAt(1.0), (Rgb{0, 0, 0})); }

TEST(LedTrack, ValidateRejectsDecreasingOrNonFiniteTimes) {
  EXPECT_TRUE(RedToBlue().Validate());
  EXPECT_FALSE((LedTrack{{{2.0, {}}, {1.0, {}}}}.Validate()));
  EXPECT_FALSE((LedTrack{{{std::numeric_limits<double>::infinity(), {}}}}.Validate()));
}

TEST(FlightPhase, NamesRoundTrip) {
  for (int i = 0; i < kFlightPhaseCount; ++i) {
    const auto phase = static_cast<FlightPhase>(i);
    EXPECT_EQ(ParseFlightPhase(FlightPhaseName(phase)), phase);
  }
  EXPECT_EQ(FlightPhaseName(FlightPhase::kTransition), "transition");
  EXPECT_FALSE(ParseFlightPhase("hovering"));
}

TEST(DroneTrack, ReportsThePhaseAtATimeAndGroundOutsideAllSpans) {
  DroneTrack drone;
  drone.path = PiecewisePolynomial::Constant(Eigen::Vector3d::Zero(), 0.0, 10.0);
  drone.phases = {{0.0, 2.0, FlightPhase::kTakeoff},
                  {2.0, 6.0, FlightPhase::kActive},
                  {7.0, 9.0, FlightPhase::kLanding}};
  ASSERT_TRUE(drone.Validate());
  EXPECT_EQ(drone.PhaseAt(-1.0), FlightPhase::kGround);
  EXPECT_EQ(drone.PhaseAt(0.0), FlightPhase::kTakeoff);
  EXPECT_EQ(drone.PhaseAt(2.0), FlightPhase::kActive);
  EXPECT_EQ(drone.PhaseAt(6.5), FlightPhase::kGround);
  EXPECT_EQ(drone.PhaseAt(8.0), FlightPhase::kLanding);
  EXPECT_EQ(drone.PhaseAt(9.0), FlightPhase::kGround);
}

TEST(DroneTrack, ValidateRejectsOverlappingOrEmptyPhaseSpans) {
  DroneTrack drone;
  drone.path = PiecewisePolynomial::Constant(Eigen::Vector3d::Zero(), 0.0, 10.0);
  drone.phases = {{0.0, 3.0, FlightPhase::kTakeoff}, {2.0, 6.0, FlightPhase::kActive}};
  EXPECT_FALSE(drone.Validate());
  drone.phases = {{2.0, 2.0, FlightPhase::kActive}};
  EXPECT_FALSE(drone.Validate());
  drone.phases = {{0.0, 1.0, static_cast<FlightPhase>(9)}};
  EXPECT_FALSE(drone.Validate());
}

}  // namespace
}  // namespace swan
