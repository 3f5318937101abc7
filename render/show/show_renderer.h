// Draws a drone show (the Show inside a ShowPlan or a SafeShow) at any show time with OpenGL 3.3
// core (DESIGN.md §6): a night sky over a dark ground that fades into the horizon, the pads,
// the flight volume as a wireframe box, optional fading trails, and the drones as instanced
// screen-facing impostor spheres with an additive glow in their LED colour (show_scene.h says
// which drones and colours; positions are evaluated on the CPU in parallel and uploaded each
// frame).
//
// The picture is the one camera.h's ProjectToPixel describes: a drone's centre lands exactly on
// the pixel ProjectToPixel gives for its position, up to float rounding.
//
// Threads and GL: the renderer's GlContext must be current on the calling thread for every call,
// including destruction, and must outlive the renderer.
#pragma once

#include <memory>
#include <opencv2/core/mat.hpp>

#include "core/common/error.h"
#include "core/model/show.h"
#include "render/camera.h"
#include "render/gl/gl_context.h"
#include "render/show/show_scene.h"

namespace swan::render {

class ShowRenderer {
 public:
  // Compiles the shaders and allocates buffers on `context` (current). kInternal if the driver
  // rejects the shaders.
  static Expected<std::unique_ptr<ShowRenderer>> Create(const GlContext& context);
  ~ShowRenderer();
  ShowRenderer(const ShowRenderer&) = delete;
  ShowRenderer& operator=(const ShowRenderer&) = delete;

  // The show to draw from now on. The renderer keeps a reference: `show` must stay alive and
  // unchanged until the next SetShow or the renderer's destruction. Computes ShowBounds and
  // uploads the pads. `show` must be valid (Show::Validate).
  void SetShow(const Show& show);
  // ShowBounds of the current show (the box around the origin before SetShow), for framing
  // cameras with PresetCamera.
  [[nodiscard]] const Bounds& ShowBox() const;

  // Draws the show at `t` seconds seen by `camera` into the framebuffer bound now, over the
  // viewport (0, 0, width, height), which the caller's framebuffer must cover. For host contexts
  // (the GUI). Leaves blending and depth testing disabled and no program or vertex array bound.
  // kInvalidArgument for a size below 1 x 1; kInvalidParams for invalid options.
  Expected<void> Draw(double t, const Camera& camera, int width, int height,
                      const ShowRenderOptions& options);

  // Draws into the renderer's own framebuffer (reallocated when the size changes) and returns
  // the picture as 8-bit BGR (CV_8UC3), top row first. Errors as Draw, plus Framebuffer's.
  Expected<cv::Mat> Render(double t, const Camera& camera, int width, int height,
                           const ShowRenderOptions& options);

  // Draws into the own framebuffer like Render and waits for the GL to finish, without reading
  // back: the cost of drawing alone (`swan bench render`).
  Expected<void> RenderWithoutReadback(double t, const Camera& camera, int width, int height,
                                       const ShowRenderOptions& options);

 private:
  struct Impl;
  explicit ShowRenderer(std::unique_ptr<Impl> impl);
  std::unique_ptr<Impl> impl_;
};

}  // namespace swan::render
