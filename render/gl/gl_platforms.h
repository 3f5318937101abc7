// The off-screen providers behind GlContext::CreateOffscreen. Internal to render/gl.
#pragma once

#include <memory>

#include "core/common/error.h"
#include "render/gl/gl_context.h"

namespace swan::render::internal {

// An OSMesa OpenGL 3.3 core context, already current. kUnavailable with the reason (library not
// found, missing symbols, context creation refused).
Expected<std::unique_ptr<GlPlatform>> CreateOsMesaPlatform();

// An EGL surfaceless OpenGL 3.3 core context, already current. kUnavailable with the reason
// (library not found, no EGL_MESA_platform_surfaceless, no suitable config, ...).
Expected<std::unique_ptr<GlPlatform>> CreateEglPlatform();

}  // namespace swan::render::internal
