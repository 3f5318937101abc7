// The `video` stage's default backend: the offline studio, rendered with GL (render/studio), so
// it is attached here above core. It maps the prompt to a studio scene (core/video/
// studio_mapping.h), renders the clip off-screen, and writes the video (frames/, video.json) with
// the studio's ground truth beside it (ground_truth/: masks and surface-coordinate maps).
#pragma once

#include "core/pipeline/stage.h"

namespace swan::app {

pipeline::StageBackend StudioVideoBackend();

}  // namespace swan::app
