// The `video` stage: PromptSpec -> Video (frames/ + video.json).
// Backends defined here: "import" (a user's video file) and "comfyui" (generative, GPU server).
// The default "studio" backend renders with GL, so the application layer attaches it
// (StageRegistry::AddBackend) and the stage's parameters include the studio's.
#pragma once

#include <string>

#include "core/common/params.h"
#include "core/pipeline/stage.h"
#include "core/studio/studio_scene.h"
#include "core/video/video_import.h"

namespace swan::video {

struct ComfyParams {
  std::string url = "http://127.0.0.1:8188";
  bool image_to_video = true;
  std::string image_workflow = "z_image_turbo_t2i";
  std::string video_workflow = "wan22_i2v_fp8_4step";
  int width = 1280;
  int height = 720;
  int frames = 81;
  double fps = 16.0;
  double job_timeout_s = 3600.0;
  double request_timeout_s = 120.0;
};

const ParamTable<ComfyParams>& ComfyParamTable();

struct VideoParams {
  // The studio backend: when `studio_from_prompt`, the subject, motion capture, colours and
  // background come from the prompt (studio_mapping.h) and override those fields.
  studio::StudioParams studio;
  bool studio_from_prompt = true;
  ComfyParams comfy;
  ImportParams import;

  [[nodiscard]] Expected<void> Validate() const { return studio.Validate(); }
};

// Parameters of the video stage: the studio's (unprefixed), comfy_* and import_*.
const ParamTable<VideoParams>& VideoParamTable();

pipeline::StageDefinition VideoStageDefinition();

}  // namespace swan::video
