// `swan export` on a safe-show artifact, as a user runs it.
#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>

#include "core/model/safe_show.h"
#include "tests/core/export/export_test_show.h"
#include "tests/support/cli_runner.h"
#include "tests/support/temp_dir.h"

namespace swan {
namespace {

using testing::Swan;

void WriteShow(const testing::TempDir& dir) {
  const SafeShow safe = export_::testing::MakeTestSafeShow({.drones = 4, .duration_s = 16.0});
  ASSERT_TRUE(SaveSafeShow(safe, dir / "safe"));
}

TEST(SwanExportCli, ExportsASafeShowInTheChosenFormatWithItsCertificate) {
  testing::TempDir dir;
  WriteShow(dir);
  const auto r = Swan(dir, "export safe --format skyc --format crazyflie -o out --json");
  ASSERT_EQ(r.status, 0) << r.err << r.out;
  const auto summary = nlohmann::json::parse(r.out);
  ASSERT_EQ(summary["formats"].size(), 2u);
  for (const auto& f : summary["formats"]) {
    EXPECT_TRUE(f["certificate_passed"].get<bool>());
    EXPECT_LE(f["max_fit_error_m"].get<double>(), 0.01);
  }
  EXPECT_TRUE(std::filesystem::exists(dir / "out/skyc/show.skyc"));
  EXPECT_TRUE(std::filesystem::exists(dir / "out/crazyflie/drone_0003/trajectory.bin"));
  EXPECT_TRUE(std::filesystem::exists(dir / "out/crazyflie/safety_certificate.json"));
  EXPECT_FALSE(std::filesystem::exists(dir / "out/csv"));
}

TEST(SwanExportCli, AnUnknownFormatOrAnImpossibleBoundIsRefusedWithoutWriting) {
  testing::TempDir dir;
  WriteShow(dir);
  const auto bad_format = Swan(dir, "export safe --format kml -o out");
  EXPECT_EQ(bad_format.status, ExitStatusFor(ErrorCode::kInvalidArgument)) << bad_format.err;
  EXPECT_NE(bad_format.err.find("crazyflie, crazyswarm2, skyc or csv"), std::string::npos);
  const auto bad_bound = Swan(dir, "export safe --max-fit-error-m 0.0001 -o out");
  EXPECT_EQ(bad_bound.status, ExitStatusFor(ErrorCode::kInvalidParams)) << bad_bound.err;
  EXPECT_FALSE(std::filesystem::exists(dir / "out"));
}

TEST(SwanExportCli, AFailingFormatExitsInfeasibleNamingItWhileThePassingOnesAreWritten) {
  testing::TempDir dir;
  // Drone 1's colours flicker every frame: its light programme is too long for the
  // Crazyflie's light memory, while the other formats hold it.
  const SafeShow safe = export_::testing::MakeTestSafeShow(
      {.drones = 2, .duration_s = 60.0, .flickering_drones = {1}});
  ASSERT_TRUE(SaveSafeShow(safe, dir / "safe"));
  const auto r = Swan(dir, "export safe -o out --json");
  EXPECT_EQ(r.status, ExitStatusFor(ErrorCode::kInfeasible)) << r.err << r.out;
  EXPECT_NE(r.err.find("crazyflie export not written"), std::string::npos) << r.err;
  EXPECT_NE(r.err.find("drone_0001"), std::string::npos) << r.err;
  EXPECT_NE(r.err.find("led_tolerance_levels"), std::string::npos) << r.err;
  const auto summary = nlohmann::json::parse(r.out);
  EXPECT_FALSE(summary["passed"].get<bool>());
  EXPECT_EQ(summary["failed_formats"], nlohmann::json::array({"crazyflie"}));
  EXPECT_EQ(summary["error"]["code"], "infeasible");
  for (const auto& f : summary["formats"]) {
    EXPECT_EQ(f["status"], f["format"] == "crazyflie" ? "failed" : "passed") << f.dump();
  }
  EXPECT_FALSE(std::filesystem::exists(dir / "out/crazyflie"));
  EXPECT_TRUE(std::filesystem::exists(dir / "out/skyc/show.skyc"));
  EXPECT_TRUE(std::filesystem::exists(dir / "out/csv/drone_0001.csv"));
  EXPECT_TRUE(std::filesystem::exists(dir / "out/crazyswarm2/drone_0001.csv"));
  const auto written = nlohmann::json::parse(std::ifstream(dir / "out/export.json"));
  EXPECT_EQ(written["failed_formats"], summary["failed_formats"]);
}

}  // namespace
}  // namespace swan
