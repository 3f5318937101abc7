#include "render/show/synthetic_show.h"

#include <gtest/gtest.h>

#include <string>

#include "core/model/show_plan.h"
#include "tests/data/synthetic_show.h"
#include "tests/support/temp_dir.h"

namespace swan::render {
namespace {

TEST(SyntheticShow, IsAValidShowAndTheSameForTheSameParameters) {
  auto a = MakeSyntheticShow({});
  auto b = MakeSyntheticShow({});
  ASSERT_TRUE(a) << a.error().message;
  ASSERT_TRUE(b);
  EXPECT_TRUE(a->Validate()) << a->Validate().error().message;
  EXPECT_EQ(a->DroneCount(), 120);
  EXPECT_EQ(TrajectoriesHash(*a), TrajectoriesHash(*b));
  SyntheticShowParams other;
  other.drone_count = 121;
  EXPECT_NE(TrajectoriesHash(*a), TrajectoriesHash(*MakeSyntheticShow(other)));
}

TEST(SyntheticShow, StartsAndEndsOnThePadsAndFliesTheFormationInBetween) {
  const Show show = *MakeSyntheticShow({});
  for (const DroneTrack& drone : show.drones) {
    EXPECT_NEAR(drone.pad_m.z(), 0.0, 1e-12);
    EXPECT_TRUE(drone.path.Evaluate(0.0).isApprox(drone.pad_m, 1e-9));
    EXPECT_LT((drone.path.Evaluate(show.duration_s) - drone.pad_m).norm(), 1e-9);
  }
  int airborne = 0;
  for (const DroneTrack& drone : show.drones) {
    if (drone.path.Evaluate(12.0).z() > 1.0) ++airborne;
  }
  EXPECT_EQ(airborne, 114) << "every drone but the six spares";
}

TEST(SyntheticShow, HasSparesLateDronesReassignmentsAndDarkDronesForTheRendererToShow) {
  const Show show = *MakeSyntheticShow({});
  const DroneTrack& spare = show.drones[19];
  EXPECT_TRUE(spare.leds.keyframes.empty());
  EXPECT_TRUE(spare.phases.empty());
  const DroneTrack& late = show.drones[17];
  EXPECT_EQ(late.PhaseAt(10.0), FlightPhase::kTakeoff);
  const DroneTrack& reassigned = show.drones[13];
  EXPECT_EQ(reassigned.PhaseAt(13.8), FlightPhase::kTransition);
  const Rgb dark = reassigned.leds.ColourAt(13.8);
  EXPECT_EQ(dark, (Rgb{0, 0, 0}));
  const DroneTrack& blinker = show.drones[4];
  EXPECT_EQ(blinker.leds.ColourAt(12.0), (Rgb{0, 0, 0}));
  EXPECT_NE(blinker.leds.ColourAt(9.0), (Rgb{0, 0, 0}));
}

TEST(SyntheticShow, InvalidParametersNameTheField) {
  SyntheticShowParams params;
  params.drone_count = 0;
  auto show = MakeSyntheticShow(params);
  ASSERT_FALSE(show);
  EXPECT_EQ(show.error().code, ErrorCode::kInvalidParams);
  EXPECT_NE(show.error().message.find("drone_count"), std::string::npos);
}

TEST(SyntheticShowFixture, WritesAShowPlanArtifactThatLoadsBackUnchanged) {
  testing::TempDir dir;
  testing::WriteSyntheticShowPlan(dir / "plan");
  auto plan = LoadShowPlan(dir / "plan");
  ASSERT_TRUE(plan) << plan.error().message;
  EXPECT_EQ(TrajectoriesHash(plan->show), TrajectoriesHash(testing::SyntheticShowPlan().show));
}

}  // namespace
}  // namespace swan::render
