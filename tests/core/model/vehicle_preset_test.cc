#include "core/model/vehicle_preset.h"

#include <gtest/gtest.h>

namespace swan {
namespace {

TEST(VehiclePresetTest, EveryNamedPresetIsFoundWithPositiveLimits) {
  for (const auto& name : VehiclePresetNames()) {
    auto preset = FindVehiclePreset(name);
    ASSERT_TRUE(preset) << name;
    EXPECT_EQ(preset->name, name);
    EXPECT_GT(preset->base_distance_m, 0.0);
    EXPECT_GE(preset->envelope_xy_m, preset->base_distance_m);
    EXPECT_GE(preset->envelope_z_m, preset->envelope_xy_m);
    EXPECT_GT(preset->max_speed_mps, 0.0);
    EXPECT_GT(preset->max_accel_mps2, 0.0);
    EXPECT_LT(preset->min_thrust_mps2, kGravityMps2);
    EXPECT_GT(preset->max_thrust_mps2, kGravityMps2);
    EXPECT_FALSE(preset->flight_volume_m.isEmpty());
    EXPECT_EQ(preset->flight_volume_m.min().z(), 0.0);
  }
}

TEST(VehiclePresetTest, TheIndoorPresetIsThePapersHall) {
  auto preset = FindVehiclePreset("crazyflie-indoor");
  ASSERT_TRUE(preset);
  EXPECT_DOUBLE_EQ(preset->max_speed_mps, 1.73);
  EXPECT_DOUBLE_EQ(preset->max_accel_mps2, 2.83);
  EXPECT_DOUBLE_EQ(preset->base_distance_m, 0.15);
  EXPECT_EQ(preset->default_plane, ShowPlane::kHorizontal);
  EXPECT_DOUBLE_EQ(preset->flight_volume_m.sizes().x(), 7.0);
  EXPECT_DOUBLE_EQ(preset->flight_volume_m.sizes().z(), 2.0);
}

TEST(VehiclePresetTest, AnUnknownPresetIsAnInvalidParameterListingTheKnownOnes) {
  auto preset = FindVehiclePreset("jumbo");
  ASSERT_FALSE(preset);
  EXPECT_EQ(preset.error().code, ErrorCode::kInvalidParams);
  EXPECT_NE(preset.error().message.find("crazyflie-sim"), std::string::npos);
}

}  // namespace
}  // namespace swan
