#include "core/simulate/simulate_stage.h"

#include <nlohmann/json.hpp>

#include "core/model/flight_log.h"
#include "core/model/safe_show.h"
#include "core/simulate/simulate.h"

namespace swan::simulate {

pipeline::StageDefinition SimulateStageDefinition() {
  pipeline::StageDefinition stage;
  stage.name = "simulate";
  stage.title = "Flight simulation";
  stage.doc = "Flies the safe show in a quadrotor simulator";
  stage.inputs = {"safety"};
  stage.params = SimulateParamTable().Schema();

  pipeline::StageBackend rigid;
  rigid.name = "rigid-body";
  rigid.doc = "Crazyflie rigid-body dynamics (RK4) with a geometric SE(3) tracking controller";
  rigid.run = [](const pipeline::StageContext& ctx) -> Expected<pipeline::StageOutcome> {
    auto params = SimulateParamTable().FromJson(ctx.params);
    if (!params) return tl::unexpected<Error>(params.error());
    // The stage's noise stream is a function of the project seed only.
    params->seed = static_cast<std::uint64_t>(ctx.project.seed) ^ 0x53494d554c415445ULL;
    auto safe = LoadSafeShow(ctx.Input("safety").dir, ctx.progress.Sub(0.0, 0.05));
    if (!safe) return tl::unexpected<Error>(safe.error());
    auto result = SimulateShow(*safe, *params, ctx.progress.Sub(0.05, 0.95));
    if (!result) return tl::unexpected<Error>(result.error());
    if (auto saved = SaveFlightLog(result->log, ctx.output_dir, ctx.progress.Sub(0.95, 1.0));
        !saved) {
      return tl::unexpected<Error>(saved.error());
    }
    pipeline::StageOutcome outcome;
    outcome.diagnostics = std::move(result->diagnostics);
    return outcome;
  };
  stage.backends = {std::move(rigid)};
  stage.default_backend = "rigid-body";
  stage.describe = [](const std::filesystem::path& dir) -> Expected<nlohmann::json> {
    auto log = LoadFlightLog(dir);
    if (!log) return tl::unexpected<Error>(log.error());
    return nlohmann::json{{"drones", log->drone_count},
                          {"frames", log->frame_count},
                          {"rate_hz", log->rate_hz},
                          {"duration_s", log->EndTime() - log->start_time_s},
                          {"command_latency_s", log->command_latency_s},
                          {"vehicle_model", log->vehicle_model}};
  };
  return stage;
}

}  // namespace swan::simulate
