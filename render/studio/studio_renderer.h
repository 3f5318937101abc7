// Rasterises studio scenes (core/studio/studio_scene.h) with OpenGL 3.3 core: textured subject
// parts and set under soft diffuse light (StudioLighting: a wrapped key light plus sky and ground
// light, no shadows), and the ground truth of each frame.
//
// Colour is drawn at supersample x supersample samples per pixel and box-filtered down
// (anti-aliased edges). Ground truth is drawn in a second pass at the output size, one sample at
// each pixel centre, with the same depth test: a pixel's surface sample is the frontmost surface
// through its centre (the water hides the whale below the surface, the near legs hide the far
// ones), so the mask is exactly the support of the surface map. Albedo textures are sRGB-encoded;
// light is applied in linear RGB (sRGB approximated by a gamma of 2).
//
// The picture follows render/camera.h: a world point lands on the pixel ProjectToPixel gives for
// ToRenderCamera(frame.camera).
//
// Threads and GL: the GlContext must be current on the calling thread for every call, including
// destruction, and must outlive the renderer.
#pragma once

#include <memory>
#include <opencv2/core/mat.hpp>

#include "core/common/error.h"
#include "core/common/progress.h"
#include "core/studio/studio_ground_truth.h"
#include "core/studio/studio_scene.h"
#include "render/camera.h"
#include "render/gl/gl_context.h"

namespace swan::render {

// The render::Camera with the same fields as `camera`.
[[nodiscard]] Camera ToRenderCamera(const studio::StudioCamera& camera);

// One rendered frame.
struct StudioFrameImages {
  cv::Mat bgr;      // CV_8UC3, the scene's size
  cv::Mat mask;     // CV_8UC1: 255 where a subject part is visible, else 0
  cv::Mat surface;  // CV_16UC3 as in studio_ground_truth.h; empty unless requested
};

class StudioRenderer {
 public:
  // Compiles the shaders and uploads `scene`'s textures and set on `context` (current). The
  // renderer keeps a copy of the scene (cheap: shared state). kInternal if the driver rejects
  // the shaders; Framebuffer's errors for a size the GL cannot hold.
  static Expected<std::unique_ptr<StudioRenderer>> Create(const GlContext& context,
                                                          const studio::StudioScene& scene);
  ~StudioRenderer();
  StudioRenderer(const StudioRenderer&) = delete;
  StudioRenderer& operator=(const StudioRenderer&) = delete;

  // Draws `frame` (posed from this renderer's scene). kInternal if the GL reports an error.
  Expected<StudioFrameImages> Render(const studio::PosedFrame& frame, bool surface_map = true);

 private:
  struct Impl;
  explicit StudioRenderer(std::unique_ptr<Impl> impl);
  std::unique_ptr<Impl> impl_;
};

// Renders every frame of `scene` into a clip: the video and its ground truth (surface maps when
// scene.Params().surface_maps). Poses frames in parallel and draws them in order on `context`
// (current on the calling thread). Reports progress per frame and stops with kCancelled between
// frames when cancelled.
[[nodiscard]] Expected<studio::StudioClip> RenderStudioClip(const GlContext& context,
                                                            const studio::StudioScene& scene,
                                                            const Progress& progress = {});

// As above on a new off-screen context made for the call (GlContext::CreateOffscreen) and
// destroyed before it returns; a caller with a context of its own makes it current again
// afterwards. kUnavailable when no context can be made.
[[nodiscard]] Expected<studio::StudioClip> RenderStudioClip(const studio::StudioScene& scene,
                                                            const Progress& progress = {});

}  // namespace swan::render
