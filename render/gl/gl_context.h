// An OpenGL 3.3 core context chosen at run time (DESIGN.md §6), with its own table of GL entry
// points.
//
// Providers:
//   osmesa  Mesa's off-screen renderer (libOSMesa.so.8, loaded with dlopen). The default on
//           Debian 12, where it gives llvmpipe with GL 4.5 core.
//   egl     EGL on the surfaceless platform (EGL_MESA_platform_surfaceless, libEGL.so.1 loaded
//           with dlopen), for Mesa >= 25.1 where OSMesa is gone, and for GPU drivers.
//   host    A context someone else created and made current (Qt's QOpenGLWidget): we only load
//           its entry points.
// CreateOffscreen(kAuto) tries osmesa, then egl; the environment variable SWAN_GL=osmesa|egl
// replaces kAuto by that provider. libGL is never loaded, so OSMesa and libGL cannot clash.
//
// Off-screen contexts have no usable default framebuffer: everything draws into a Framebuffer
// (framebuffer.h) and reads back. The GL function table is reached through Gl(); include
// <glad/gl.h> (generated at build time, see render/gl/CMakeLists.txt) to call through it. This
// header deliberately does not include it, so Qt code can include this header next to Qt's own
// GL headers.
//
// Threads: a context is current on at most one thread at a time; MakeCurrent() binds it to the
// calling thread. GL objects made while one context is current belong to that context and must
// be destroyed while it is current again (every RAII wrapper in render/ does this through the
// table it was created with, so keep the context alive longer than the objects).
#pragma once

#include <functional>
#include <memory>
#include <string>
#include <string_view>

#include "core/common/error.h"

struct GladGLContext;

namespace swan::render {

enum class GlProvider {
  kAuto,    // CreateOffscreen: SWAN_GL if set, else osmesa, then egl.
  kOsMesa,  // "osmesa"
  kEgl,     // "egl"
  kHost,    // "host": WrapHost only.
};

// "auto", "osmesa", "egl", "host".
[[nodiscard]] std::string_view GlProviderName(GlProvider provider);
// Parses "auto", "osmesa" or "egl" (the names SWAN_GL and command lines accept); anything else is
// kInvalidArgument quoting the name and listing the valid ones.
[[nodiscard]] Expected<GlProvider> ParseGlProvider(std::string_view name);

// A GL entry point as a provider returns it, and a function that looks one up by name
// ("glClear"); it returns nullptr for unknown names.
using GlProc = void (*)();
using GetProcAddressFn = std::function<GlProc(const char* name)>;

namespace internal {
// The window-system side of a context: binding it to the calling thread. Implemented per
// provider in render/gl.
class GlPlatform {
 public:
  virtual ~GlPlatform() = default;
  virtual Expected<void> MakeCurrent() = 0;
  virtual GlProc GetProcAddress(const char* name) = 0;
};
}  // namespace internal

class GlContext {
 public:
  // A new off-screen OpenGL >= 3.3 core context, current on the calling thread. `preference`
  // kOsMesa or kEgl tries only that provider; kAuto honours SWAN_GL, else tries osmesa then egl.
  // Errors: kUnavailable naming every provider tried and why it failed (library missing, no
  // surfaceless platform, GL version below 3.3, ...); kInvalidArgument for kHost or an unknown
  // SWAN_GL value.
  static Expected<std::unique_ptr<GlContext>> CreateOffscreen(
      GlProvider preference = GlProvider::kAuto);

  // Wraps the context that is current on the calling thread (made by the host, e.g. Qt), loading
  // its entry points through `get_proc_address`. `make_current`, when given, is what
  // MakeCurrent() calls (returning false on failure); without it MakeCurrent() assumes the host
  // keeps its context current. The host owns the context; destroying the GlContext only drops
  // the function table. Errors: kUnavailable if no context is current or it is below GL 3.3.
  static Expected<std::unique_ptr<GlContext>> WrapHost(GetProcAddressFn get_proc_address,
                                                       std::function<bool()> make_current = {});

  ~GlContext();
  GlContext(const GlContext&) = delete;
  GlContext& operator=(const GlContext&) = delete;

  // Binds the context to the calling thread. kUnavailable if the provider refuses.
  Expected<void> MakeCurrent();

  [[nodiscard]] GlProvider Provider() const { return provider_; }
  // "osmesa", "egl" or "host".
  [[nodiscard]] std::string_view ProviderName() const { return GlProviderName(provider_); }
  // GL_RENDERER and GL_VERSION as the driver reports them, e.g. "llvmpipe (LLVM 15.0.6, 256
  // bits)" and "4.5 (Core Profile) Mesa 22.3.6".
  [[nodiscard]] const std::string& RendererString() const { return renderer_; }
  [[nodiscard]] const std::string& VersionString() const { return version_; }
  // Major * 100 + minor * 10 of the context's GL version, e.g. 450.
  [[nodiscard]] int GlVersion() const { return gl_version_; }

  // The provider's entry point for `name` ("glClear"); nullptr if it has none.
  [[nodiscard]] GlProc GetProcAddress(const char* name) const {
    return platform_->GetProcAddress(name);
  }

  // The context's GL function table (see the header comment). Valid while this object lives;
  // calls through it require the context to be current.
  [[nodiscard]] const GladGLContext& Gl() const { return *gl_; }

 private:
  GlContext(GlProvider provider, std::unique_ptr<internal::GlPlatform> platform);
  // Loads the function table through the platform and reads the version strings.
  Expected<void> Load();

  GlProvider provider_;
  std::unique_ptr<internal::GlPlatform> platform_;
  std::unique_ptr<GladGLContext> gl_;
  std::string renderer_;
  std::string version_;
  int gl_version_ = 0;
};

}  // namespace swan::render
