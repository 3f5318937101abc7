// `swan bench render`: the preview renderer's headline figure (DESIGN.md §8: 2000 drones at
// 1280x720 on llvmpipe in at most 10 ms per frame), measured on the synthetic show
// (render/show/synthetic_show.h) over frames spread through its formation phase.
//
//   swan bench render [--drones 2000] [--size 1280x720] [--frames 120] [--camera audience]
//
// Prints milliseconds per frame for drawing (CPU evaluation, upload, draw and glFinish) and for
// drawing plus reading the image back; --json prints the same as one JSON object with the GL
// renderer, the provider and the thread count.
#pragma once

#include <string>

#include "app/cli/commands.h"

namespace swan::cli {

struct BenchRenderOptions {
  int drones = 2000;              // [1, 100000]
  std::string size = "1280x720";  // WxH
  int frames = 120;               // measured frames, [1, 100000]
  int warmup_frames = 10;         // not measured, [0, 1000]
  std::string camera = "audience";
};

int BenchRenderCommand(const GlobalOptions& global, const BenchRenderOptions& options);

}  // namespace swan::cli
