// EGL on Mesa's surfaceless platform through dlopen: no window system, no display server, and no
// libGL (GL entry points come from eglGetProcAddress). The display is never terminated: EGL
// shares one display per platform in a process, so terminating it would pull the rug from under
// any other context on it.
#include <dlfcn.h>

#define EGL_EGL_PROTOTYPES 0
#include <EGL/egl.h>
#include <EGL/eglext.h>

#include <algorithm>
#include <cstdio>
#include <string>
#include <string_view>

#include "render/gl/gl_platforms.h"

namespace swan::render::internal {
namespace {

template <typename Fn>
Fn LoadSymbol(void* library, const char* name) {
  return reinterpret_cast<Fn>(dlsym(library, name));
}

// True when the space-separated extension list `list` contains `name`.
bool HasExtension(const char* list, std::string_view name) {
  if (list == nullptr) return false;
  const std::string_view all(list);
  std::size_t pos = 0;
  while (pos < all.size()) {
    const std::size_t end = std::min(all.find(' ', pos), all.size());
    if (all.substr(pos, end - pos) == name) return true;
    pos = end + 1;
  }
  return false;
}

class EglPlatform final : public GlPlatform {
 public:
  ~EglPlatform() override {
    if (context_ != EGL_NO_CONTEXT) {
      if (get_current_context_() == context_) {
        make_current_(display_, EGL_NO_SURFACE, EGL_NO_SURFACE, EGL_NO_CONTEXT);
      }
      destroy_context_(display_, context_);
      release_thread_();
    }
    if (library_ != nullptr) dlclose(library_);
  }

  Expected<void> Open() {
    library_ = dlopen("libEGL.so.1", RTLD_NOW | RTLD_LOCAL | RTLD_NODELETE);
    if (library_ == nullptr) {
      const char* why = dlerror();
      return Fail(std::string("libEGL.so.1 is not installed (") + (why ? why : "dlopen failed") +
                  "); on Debian install libegl1 and libegl-mesa0");
    }
    get_proc_address_ = LoadSymbol<PFNEGLGETPROCADDRESSPROC>(library_, "eglGetProcAddress");
    query_string_ = LoadSymbol<PFNEGLQUERYSTRINGPROC>(library_, "eglQueryString");
    get_error_ = LoadSymbol<PFNEGLGETERRORPROC>(library_, "eglGetError");
    initialize_ = LoadSymbol<PFNEGLINITIALIZEPROC>(library_, "eglInitialize");
    bind_api_ = LoadSymbol<PFNEGLBINDAPIPROC>(library_, "eglBindAPI");
    choose_config_ = LoadSymbol<PFNEGLCHOOSECONFIGPROC>(library_, "eglChooseConfig");
    create_context_ = LoadSymbol<PFNEGLCREATECONTEXTPROC>(library_, "eglCreateContext");
    make_current_ = LoadSymbol<PFNEGLMAKECURRENTPROC>(library_, "eglMakeCurrent");
    get_current_context_ =
        LoadSymbol<PFNEGLGETCURRENTCONTEXTPROC>(library_, "eglGetCurrentContext");
    destroy_context_ = LoadSymbol<PFNEGLDESTROYCONTEXTPROC>(library_, "eglDestroyContext");
    release_thread_ = LoadSymbol<PFNEGLRELEASETHREADPROC>(library_, "eglReleaseThread");
    if (!get_proc_address_ || !query_string_ || !get_error_ || !initialize_ || !bind_api_ ||
        !choose_config_ || !create_context_ || !make_current_ || !get_current_context_ ||
        !destroy_context_ || !release_thread_) {
      return Fail("libEGL.so.1 lacks core EGL 1.4 functions");
    }

    const char* client_extensions = query_string_(EGL_NO_DISPLAY, EGL_EXTENSIONS);
    if (!HasExtension(client_extensions, "EGL_MESA_platform_surfaceless") ||
        !HasExtension(client_extensions, "EGL_EXT_platform_base")) {
      return Fail(
          "EGL has no surfaceless platform (EGL_MESA_platform_surfaceless); install "
          "Mesa's EGL (libegl-mesa0)");
    }
    auto get_platform_display = reinterpret_cast<PFNEGLGETPLATFORMDISPLAYEXTPROC>(
        get_proc_address_("eglGetPlatformDisplayEXT"));
    if (get_platform_display == nullptr) return Fail("eglGetPlatformDisplayEXT is missing");
    display_ = get_platform_display(EGL_PLATFORM_SURFACELESS_MESA, EGL_DEFAULT_DISPLAY, nullptr);
    if (display_ == EGL_NO_DISPLAY) return FailWithCode("eglGetPlatformDisplayEXT(surfaceless)");
    EGLint major = 0;
    EGLint minor = 0;
    if (initialize_(display_, &major, &minor) == EGL_FALSE) return FailWithCode("eglInitialize");
    const char* display_extensions = query_string_(display_, EGL_EXTENSIONS);
    if (!HasExtension(display_extensions, "EGL_KHR_surfaceless_context")) {
      return Fail("the EGL display lacks EGL_KHR_surfaceless_context");
    }
    const bool versioned = major > 1 || (major == 1 && minor >= 5) ||
                           HasExtension(display_extensions, "EGL_KHR_create_context");
    if (!versioned)
      return Fail(
          "EGL cannot request a GL 3.3 core context (EGL 1.4 without "
          "EGL_KHR_create_context)");
    if (bind_api_(EGL_OPENGL_API) == EGL_FALSE) return FailWithCode("eglBindAPI(EGL_OPENGL_API)");

    EGLConfig config = nullptr;  // EGL_NO_CONFIG_KHR
    if (!HasExtension(display_extensions, "EGL_KHR_no_config_context")) {
      const EGLint config_attribs[] = {EGL_SURFACE_TYPE, EGL_PBUFFER_BIT, EGL_RENDERABLE_TYPE,
                                       EGL_OPENGL_BIT, EGL_NONE};
      EGLint count = 0;
      if (choose_config_(display_, config_attribs, &config, 1, &count) == EGL_FALSE || count < 1) {
        return Fail("no EGL config renders desktop OpenGL");
      }
    }
    const EGLint context_attribs[] = {EGL_CONTEXT_MAJOR_VERSION,
                                      3,
                                      EGL_CONTEXT_MINOR_VERSION,
                                      3,
                                      EGL_CONTEXT_OPENGL_PROFILE_MASK,
                                      EGL_CONTEXT_OPENGL_CORE_PROFILE_BIT,
                                      EGL_NONE};
    context_ = create_context_(display_, config, EGL_NO_CONTEXT, context_attribs);
    if (context_ == EGL_NO_CONTEXT) return FailWithCode("eglCreateContext(GL 3.3 core)");
    return MakeCurrent();
  }

  Expected<void> MakeCurrent() override {
    if (make_current_(display_, EGL_NO_SURFACE, EGL_NO_SURFACE, context_) == EGL_FALSE) {
      return FailWithCode("eglMakeCurrent");
    }
    return {};
  }

  GlProc GetProcAddress(const char* name) override { return get_proc_address_(name); }

 private:
  static tl::unexpected<Error> Fail(std::string message) {
    return MakeError(ErrorCode::kUnavailable, std::move(message));
  }
  tl::unexpected<Error> FailWithCode(const char* call) const {
    char code[16];
    std::snprintf(code, sizeof(code), "0x%04X", static_cast<unsigned>(get_error_()));
    return Fail(std::string(call) + " failed with EGL error " + code);
  }

  void* library_ = nullptr;
  PFNEGLGETPROCADDRESSPROC get_proc_address_ = nullptr;
  PFNEGLQUERYSTRINGPROC query_string_ = nullptr;
  PFNEGLGETERRORPROC get_error_ = nullptr;
  PFNEGLINITIALIZEPROC initialize_ = nullptr;
  PFNEGLBINDAPIPROC bind_api_ = nullptr;
  PFNEGLCHOOSECONFIGPROC choose_config_ = nullptr;
  PFNEGLCREATECONTEXTPROC create_context_ = nullptr;
  PFNEGLMAKECURRENTPROC make_current_ = nullptr;
  PFNEGLGETCURRENTCONTEXTPROC get_current_context_ = nullptr;
  PFNEGLDESTROYCONTEXTPROC destroy_context_ = nullptr;
  PFNEGLRELEASETHREADPROC release_thread_ = nullptr;
  EGLDisplay display_ = EGL_NO_DISPLAY;
  EGLContext context_ = EGL_NO_CONTEXT;
};

}  // namespace

Expected<std::unique_ptr<GlPlatform>> CreateEglPlatform() {
  auto platform = std::make_unique<EglPlatform>();
  if (auto opened = platform->Open(); !opened) return tl::unexpected(opened.error());
  return std::unique_ptr<GlPlatform>(std::move(platform));
}

}  // namespace swan::render::internal
