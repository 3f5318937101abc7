// `swan render`: preview images and videos of a planned or filtered show.
//
//   swan render DIR --time T --camera audience|top|orbit --size WxH -o frame.png
//   swan render DIR --video preview.mp4 [--fps 30] [--beside-source [--source VIDEO_DIR]]
//
// DIR is a show artifact (a folder with show.json: a ShowPlan or a SafeShow, by its "format")
// or a project folder (project.json), whose newest cached show is used: the `safety` artifact
// if cached, else the `plan` artifact. --beside-source puts the source video on the left of
// the show, frame-synchronised (show time t shows the source frame at video time t, held at the
// clip's ends); the source is the project's cached `video` artifact, or --source for an
// artifact folder.
#pragma once

#include <filesystem>
#include <optional>
#include <string>

#include "app/cli/commands.h"
#include "core/common/error.h"
#include "core/pipeline/stage.h"

namespace swan::cli {

struct RenderOptions {
  std::filesystem::path input;      // project or show artifact folder
  std::optional<double> time_s;     // --time; default: the middle of the show
  std::string camera = "audience";  // --camera
  std::string size = "1280x720";    // --size WxH
  std::filesystem::path image;      // -o: a PNG (or any OpenCV-writable image) path
  std::filesystem::path video;      // --video: an MP4 (or .mov, .mkv) path
  double fps = 30.0;                // --fps, for --video
  bool beside_source = false;       // --beside-source
  std::filesystem::path source;     // --source: a video artifact folder
  std::string style = "lit";        // --style lit|lit-and-dark|allocation
  double trail_s = 0.0;             // --trails SECONDS
  double orbit_deg = 30.0;          // --orbit-angle: the orbit camera's azimuth for -o
  bool hide_volume = false;         // --no-volume
};

// A "WxH" size, both sides in [1, 16384]; kInvalidArgument quoting the text otherwise.
struct ImageSize {
  int width = 0;
  int height = 0;
};
Expected<ImageSize> ParseImageSize(const std::string& text);

int RenderCommand(const pipeline::StageRegistry& registry, const GlobalOptions& global,
                  const RenderOptions& options);

}  // namespace swan::cli
