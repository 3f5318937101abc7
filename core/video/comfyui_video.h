// Generative reference video through ComfyUI (the paper's T2I2V: a Z-Image Turbo start frame,
// then Wan 2.2 image-to-video; or T2V directly), for users with a GPU server.
#pragma once

#include <filesystem>
#include <string>

#include "core/common/error.h"
#include "core/common/progress.h"
#include "core/model/video.h"
#include "core/prompt/prompt_spec.h"
#include "core/video/comfyui_client.h"

namespace swan::video {

struct ComfyVideoRequest {
  ComfyServer server;
  bool image_to_video = true;  // T2I2V (paper default) or T2V
  std::string image_workflow = "z_image_turbo_t2i";
  std::string video_workflow = "wan22_i2v_fp8_4step";
  std::int64_t seed = 1;
  int width = 1280;
  int height = 720;
  int frames = 81;
  double fps = 16.0;
};

// Runs the workflows and decodes the result. The server's files are kept in `work_dir`
// (start_frame.png, video.mp4) for the user to inspect. Errors: those of ComfyClient, kNotFound
// when a workflow produced no output, kCorruptData when the downloaded video does not decode.
Expected<Video> GenerateComfyVideo(const PromptSpec& prompt, const ComfyVideoRequest& request,
                                   const std::filesystem::path& work_dir, const Progress& progress);

}  // namespace swan::video
