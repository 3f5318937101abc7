#include "core/pipeline/standard_stages.h"

#include <cassert>

#include "core/prompt/prompt_stage.h"
#include "core/video/video_stage.h"

namespace swan::pipeline {

StageRegistry StandardStages() {
  StageRegistry registry;
  auto add = [&registry](std::string name, std::string title, std::string doc,
                         std::vector<std::string> inputs) {
    StageDefinition stage;
    stage.name = std::move(name);
    stage.title = std::move(title);
    stage.doc = std::move(doc);
    stage.inputs = std::move(inputs);
    [[maybe_unused]] const auto added = registry.Add(std::move(stage));
    assert(added && "the standard stages are registered in a valid order");
  };
  [[maybe_unused]] const auto prompt_added = registry.Add(PromptStageDefinition());
  assert(prompt_added && "the prompt stage is valid");
  [[maybe_unused]] const auto video_added = registry.Add(video::VideoStageDefinition());
  assert(video_added && "the video stage is valid");
  add("segment", "Segmentation", "Masks the primary subject in every frame", {"prompt", "video"});
  add("track", "Point tracking",
      "Adaptive point tracking (Algorithm 1): trajectory segments with colours",
      {"video", "segment"});
  add("plan", "Show planning",
      "Scales, allocates (min-cost flow) and assembles C2 drone trajectories with takeoff and "
      "landing",
      {"track"});
  add("safety", "Safety filter",
      "Distributed MPC: collision-free, within speed and acceleration limits, with a certificate",
      {"plan"});
  add("simulate", "Flight simulation", "Flies the safe show in a quadrotor simulator", {"safety"});
  add("report", "Report", "Writes report.html and metrics.json",
      {"prompt", "video", "segment", "track", "plan", "safety", "simulate"});
  add("export", "Export", "Crazyflie, Crazyswarm2, Skybrush .skyc and CSV show files", {"safety"});
  return registry;
}

}  // namespace swan::pipeline
