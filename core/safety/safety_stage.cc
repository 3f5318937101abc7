#include "core/safety/safety_stage.h"

#include <nlohmann/json.hpp>

#include "core/common/atomic_file.h"
#include "core/model/safe_show.h"
#include "core/model/safety_certificate.h"
#include "core/model/show_plan.h"
#include "core/model/vehicle_preset.h"
#include "core/safety/safety_filter.h"
#include "core/safety/verify/verify.h"

namespace swan::safety {
namespace fs = std::filesystem;

inline constexpr const char* kStatsFile = "safety_stats.json";

namespace {

Expected<pipeline::StageOutcome> RunMpc(const pipeline::StageContext& ctx) {
  auto params = SafetyParamTable().FromJson(ctx.params);
  if (!params) return tl::unexpected(params.error());
  auto plan = LoadShowPlan(ctx.Input("plan").dir, ctx.progress.Sub(0.0, 0.02));
  if (!plan) return tl::unexpected(plan.error());
  auto result = FilterShow(*plan, *params, ctx.progress.Sub(0.02, 0.8));
  if (!result) return tl::unexpected(result.error());
  if (auto saved = SaveSafeShow(result->safe, ctx.output_dir, ctx.progress.Sub(0.8, 0.82));
      !saved) {
    return tl::unexpected(saved.error());
  }
  // The independent verifier certifies the flyable show (continuous time, on the polynomials
  // that are exported) and, for the report, the unconstrained plan it started from.
  auto preset = FindVehiclePreset(plan->show.vehicle_preset);
  if (!preset) return tl::unexpected(preset.error());
  const CertificateLimits limits = LimitsFor(*preset);
  VerifyOptions verify;
  verify.method = "continuous time, SafeShow polynomials";
  auto certificate = VerifyShow(result->safe.show, limits, verify, ctx.progress.Sub(0.82, 0.94));
  if (!certificate) return tl::unexpected(certificate.error());
  if (auto ok = SaveSafetyCertificate(*certificate, ctx.output_dir); !ok) {
    return tl::unexpected(ok.error());
  }
  verify.method = "continuous time, ShowPlan polynomials (before the filter)";
  auto before = VerifyShow(plan->show, limits, verify, ctx.progress.Sub(0.94, 0.99));
  if (!before) return tl::unexpected(before.error());
  {
    const fs::path plan_dir = ctx.output_dir / "plan_certificate";
    std::error_code ec;
    fs::create_directories(plan_dir, ec);
    if (auto ok = SaveSafetyCertificate(*before, plan_dir); !ok) return tl::unexpected(ok.error());
  }
  nlohmann::json stats = result->stats;
  if (auto written = WriteFileAtomic(ctx.output_dir / kStatsFile, stats.dump(2) + "\n"); !written) {
    return tl::unexpected(written.error());
  }
  pipeline::StageOutcome outcome;
  outcome.diagnostics = std::move(result->diagnostics);
  outcome.diagnostics.push_back(
      Diagnostic{Severity::kInfo, "safety.summary", std::nullopt, std::nullopt,
                 std::to_string(result->stats.drone_steps) + " drone-steps, " +
                     std::to_string(result->stats.failures) + " failures, tracking RMSE " +
                     std::to_string(result->stats.rmse_m) + " m"});
  outcome.diagnostics.push_back(Diagnostic{
      certificate->passed ? Severity::kInfo : Severity::kWarning, "safety.certificate",
      std::nullopt, std::nullopt,
      std::string("certificate ") + (certificate->passed ? "passed" : "FAILED") +
          ": min envelope distance " + std::to_string(certificate->min_envelope_distance.value) +
          " (>= 1 is clear; the plan had " + std::to_string(before->min_envelope_distance.value) +
          "), max speed " + std::to_string(certificate->max_speed_mps.value) + " m/s, max accel " +
          std::to_string(certificate->max_accel_mps2.value) + " m/s^2" +
          (certificate->passed ? "" : "; export will refuse this show")});
  return outcome;
}

}  // namespace

pipeline::StageDefinition SafetyStageDefinition() {
  pipeline::StageDefinition stage;
  stage.name = "safety";
  stage.title = "Safety filter";
  stage.doc =
      "Distributed MPC: collision-free, within speed and acceleration limits, with a certificate";
  stage.inputs = {"plan"};
  stage.params = SafetyParamTable().Schema();
  pipeline::StageBackend mpc;
  mpc.name = "mpc";
  mpc.doc = "Distributed MPC in the AxSwarm formulation, drones solved in parallel (default)";
  mpc.run = RunMpc;
  stage.backends = {std::move(mpc)};
  stage.default_backend = "mpc";
  stage.describe = [](const fs::path& dir) -> Expected<nlohmann::json> {
    auto text = ReadFileToString(dir / kStatsFile);
    if (!text) return tl::unexpected(text.error());
    auto json = nlohmann::json::parse(*text, nullptr, false);
    if (json.is_discarded()) {
      return MakeError(ErrorCode::kCorruptData, (dir / kStatsFile).string() + " is not JSON");
    }
    return json;
  };
  return stage;
}

}  // namespace swan::safety
