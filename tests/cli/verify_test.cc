// `swan verify` and `swan bench verify` as a user runs them, on saved show artifacts.
#include <gtest/gtest.h>

#include <nlohmann/json.hpp>
#include <string>

#include "core/common/atomic_file.h"
#include "core/common/error.h"
#include "core/model/safety_certificate.h"
#include "core/model/show_plan.h"
#include "tests/data/synthetic_show.h"
#include "tests/support/cli_runner.h"
#include "tests/support/temp_dir.h"

namespace swan {
namespace {

using testing::Swan;

// Two drones hovering 4 s at 1 m altitude in the indoor hall, `separation_m` apart along x.
void WriteHoverPlan(const std::filesystem::path& dir, double separation_m) {
  ShowPlan plan;
  plan.metres_per_pixel = 0.01;
  plan.show.duration_s = 4.0;
  plan.show.vehicle_preset = "crazyflie-indoor";
  plan.show.plane = ShowPlane::kHorizontal;
  for (int d = 0; d < 2; ++d) {
    DroneTrack drone;
    const Eigen::Vector3d p(separation_m * d, 0.0, 1.0);
    drone.path = PiecewisePolynomial::Constant(p, 0.0, 4.0, 3);
    drone.phases = {{0.0, 4.0, FlightPhase::kActive}};
    drone.pad_m = Eigen::Vector3d(separation_m * d, 0.0, 0.0);
    plan.show.drones.push_back(std::move(drone));
  }
  ASSERT_TRUE(SaveShowPlan(plan, dir));
}

TEST(SwanVerifyCli, ASafePlanPassesWithExitZeroAndPrintsTheCertificate) {
  testing::TempDir dir;
  WriteHoverPlan(dir / "plan", 1.0);
  const auto r = Swan(dir, "verify plan");
  ASSERT_EQ(r.status, 0) << r.out << r.err;
  EXPECT_NE(r.out.find("PASSED"), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("min envelope distance"), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("crazyflie-indoor"), std::string::npos) << r.out;
}

TEST(SwanVerifyCli, TwoDronesInsideEachOthersEnvelopeFailWithTheInfeasibleStatus) {
  testing::TempDir dir;
  WriteHoverPlan(dir / "plan", 0.1);
  const auto r = Swan(dir, "verify plan --json -o cert");
  ASSERT_EQ(r.status, ExitStatusFor(ErrorCode::kInfeasible)) << r.out << r.err;
  const auto j = nlohmann::json::parse(r.out);
  EXPECT_FALSE(j["passed"].get<bool>());
  EXPECT_EQ(j["artifact"], "show plan");
  EXPECT_EQ(j["min_envelope_distance"]["drone"], 0);
  EXPECT_EQ(j["min_envelope_distance"]["other_drone"], 1);
  EXPECT_NEAR(j["min_envelope_distance"]["value"].get<double>(), 0.1 / 0.225, 1e-6);
  bool envelope = false;
  for (const auto& d : j["diagnostics"]) envelope = envelope || d["code"] == "verify.envelope";
  EXPECT_TRUE(envelope) << r.out;
  auto saved = LoadSafetyCertificate(dir / "cert");
  ASSERT_TRUE(saved) << saved.error().message;
  EXPECT_FALSE(saved->passed);
}

TEST(SwanVerifyCli, TheSyntheticShowFixtureIsVerifiedAgainstANamedPreset) {
  testing::TempDir dir;
  render::SyntheticShowParams params;
  params.drone_count = 40;
  testing::WriteSyntheticShowPlan(dir / "plan", params);
  // The fixture's preset ("synthetic") has no limits: the error says what to pass.
  const auto unknown = Swan(dir, "verify plan");
  EXPECT_EQ(unknown.status, ExitStatusFor(ErrorCode::kInvalidParams)) << unknown.err;
  EXPECT_NE(unknown.err.find("--preset"), std::string::npos) << unknown.err;

  const auto r = Swan(dir, "verify plan --preset crazyflie-sim --json");
  const auto j = nlohmann::json::parse(r.out);
  EXPECT_EQ(r.status, j["passed"].get<bool>() ? 0 : ExitStatusFor(ErrorCode::kInfeasible));
  EXPECT_EQ(j["vehicle_preset"], "crazyflie-sim");
  EXPECT_EQ(j["format"], "swan-safety-certificate");
  EXPECT_FALSE(j["trajectories_hash"].get<std::string>().empty());
}

TEST(SwanVerifyCli, AMissingPathIsNotFoundAndAnExportedFileIsNotSupportedYet) {
  testing::TempDir dir;
  EXPECT_EQ(Swan(dir, "verify nowhere").status, ExitStatusFor(ErrorCode::kNotFound));
  ASSERT_TRUE(WriteFileAtomic(dir / "show.csv", std::string("t,x,y,z\n")));
  const auto r = Swan(dir, "verify show.csv");
  EXPECT_EQ(r.status, ExitStatusFor(ErrorCode::kInvalidArgument));
  EXPECT_NE(r.err.find("not supported yet"), std::string::npos) << r.err;
}

TEST(SwanVerifyCli, BenchVerifyPrintsItsTimingAsJson) {
  testing::TempDir dir;
  const auto r = Swan(dir, "bench verify --drones 20 --duration 8 --json");
  ASSERT_EQ(r.status, 0) << r.err;
  const auto j = nlohmann::json::parse(r.out);
  EXPECT_EQ(j["benchmark"], "verify");
  EXPECT_EQ(j["drones"], 20);
  EXPECT_GT(j["wall_s"].get<double>(), 0.0);
}

}  // namespace
}  // namespace swan
