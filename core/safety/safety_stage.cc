#include "core/safety/safety_stage.h"

#include <nlohmann/json.hpp>

#include "core/common/atomic_file.h"
#include "core/model/safe_show.h"
#include "core/model/show_plan.h"
#include "core/safety/safety_filter.h"

namespace swan::safety {
namespace fs = std::filesystem;

inline constexpr const char* kStatsFile = "safety_stats.json";

namespace {

Expected<pipeline::StageOutcome> RunMpc(const pipeline::StageContext& ctx) {
  auto params = SafetyParamTable().FromJson(ctx.params);
  if (!params) return tl::unexpected(params.error());
  auto plan = LoadShowPlan(ctx.Input("plan").dir, ctx.progress.Sub(0.0, 0.02));
  if (!plan) return tl::unexpected(plan.error());
  auto result = FilterShow(*plan, *params, ctx.progress.Sub(0.02, 0.95));
  if (!result) return tl::unexpected(result.error());
  if (auto saved = SaveSafeShow(result->safe, ctx.output_dir, ctx.progress.Sub(0.95, 1.0));
      !saved) {
    return tl::unexpected(saved.error());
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
