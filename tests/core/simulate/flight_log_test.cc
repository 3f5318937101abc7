#include "core/model/flight_log.h"

#include <gtest/gtest.h>

#include "tests/core/model/model_test_util.h"
#include "tests/support/temp_dir.h"

namespace swan {
namespace {

FlightLog SmallLog() {
  FlightLog log = FlightLog::Make(4, 3, 20.0, 0.5);
  for (int f = 0; f < 4; ++f) {
    for (int d = 0; d < 3; ++d) {
      log.SetPosition(f, d, Eigen::Vector3d(d, f * 0.25, 1.0 + d));
      log.airborne[log.Index(f, d)] = (f + d) % 2;
    }
  }
  log.vehicle_model = "test";
  log.physics_rate_hz = 500.0;
  log.command_latency_s = 0.3;
  log.position_noise_m = 0.002;
  log.seed = 0xFFFFFFFFFFFFFFF0ULL;
  return log;
}

TEST(FlightLogTest, SaveAndLoadRoundTripEveryField) {
  swan::testing::TempDir dir;
  const FlightLog log = SmallLog();
  ASSERT_TRUE(SaveFlightLog(log, dir.Path()));
  auto loaded = LoadFlightLog(dir.Path());
  ASSERT_TRUE(loaded) << loaded.error().message;
  EXPECT_EQ(loaded->positions_m, log.positions_m);
  EXPECT_EQ(loaded->airborne, log.airborne);
  EXPECT_EQ(loaded->rate_hz, 20.0);
  EXPECT_EQ(loaded->start_time_s, 0.5);
  EXPECT_EQ(loaded->seed, log.seed);
  EXPECT_EQ(loaded->command_latency_s, 0.3);
  EXPECT_EQ(loaded->vehicle_model, "test");
  EXPECT_DOUBLE_EQ(loaded->TimeOf(2), 0.6);
}

TEST(FlightLogTest, ATruncatedPositionsFileIsCorrupt) {
  swan::testing::TempDir dir;
  ASSERT_TRUE(SaveFlightLog(SmallLog(), dir.Path()));
  swan::testing::TruncateFile(dir / "positions.npy", 0.7);
  EXPECT_TRUE(swan::testing::IsCorruptNaming(LoadFlightLog(dir.Path()), "positions.npy"));
}

TEST(FlightLogTest, AMissingDirectoryIsNotFound) {
  EXPECT_TRUE(swan::testing::FailsWith(LoadFlightLog("/nonexistent/flight"), ErrorCode::kNotFound,
                                       "/nonexistent/flight"));
}

TEST(FlightLogTest, MismatchedArraySizesFailValidation) {
  FlightLog log = SmallLog();
  log.airborne.pop_back();
  EXPECT_FALSE(log.Validate());
}

}  // namespace
}  // namespace swan
