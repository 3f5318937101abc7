// OSMesa through dlopen, so that a build on a Mesa without OSMesa (>= 25.1) still links and runs
// with EGL, and so that libGL is never pulled in. The handful of constants below are the stable
// values from Mesa's GL/osmesa.h (that header includes GL/gl.h, which must not meet glad's).
#include <dlfcn.h>

#include <array>
#include <cstdint>
#include <string>
#include <vector>

#include "render/gl/gl_platforms.h"

namespace swan::render::internal {
namespace {

constexpr int kOsMesaFormat = 0x22;
constexpr int kOsMesaDepthBits = 0x30;
constexpr int kOsMesaStencilBits = 0x31;
constexpr int kOsMesaProfile = 0x33;
constexpr int kOsMesaCoreProfile = 0x34;
constexpr int kOsMesaContextMajorVersion = 0x36;
constexpr int kOsMesaContextMinorVersion = 0x37;
constexpr int kGlRgba = 0x1908;
constexpr unsigned kGlUnsignedByte = 0x1401;

// OSMesaContext is an opaque pointer.
using OsMesaContext = void*;
using CreateContextAttribsFn = OsMesaContext (*)(const int* attribs, OsMesaContext share);
using MakeCurrentFn = unsigned char (*)(OsMesaContext ctx, void* buffer, unsigned type, int width,
                                        int height);
using GetCurrentContextFn = OsMesaContext (*)();
using DestroyContextFn = void (*)(OsMesaContext ctx);
using GetProcAddressFn = GlProc (*)(const char* name);

// The context draws only into framebuffer objects; the window-system buffer OSMesa insists on
// is a single pixel.
constexpr int kBufferSidePx = 1;

template <typename Fn>
Fn LoadSymbol(void* library, const char* name) {
  return reinterpret_cast<Fn>(dlsym(library, name));
}

class OsMesaPlatform final : public GlPlatform {
 public:
  ~OsMesaPlatform() override {
    if (context_ != nullptr) {
      if (get_current_() == context_) make_current_(nullptr, nullptr, 0, 0, 0);
      destroy_(context_);
    }
    // RTLD_NODELETE keeps the library mapped: Mesa does not survive being unloaded and reloaded.
    if (library_ != nullptr) dlclose(library_);
  }

  Expected<void> Open() {
    std::string failures;
    for (const char* name : {"libOSMesa.so.8", "libOSMesa.so"}) {
      library_ = dlopen(name, RTLD_NOW | RTLD_LOCAL | RTLD_NODELETE);
      if (library_ != nullptr) break;
      const char* why = dlerror();
      failures += std::string(failures.empty() ? "" : "; ") + (why != nullptr ? why : name);
    }
    if (library_ == nullptr) {
      return MakeError(ErrorCode::kUnavailable,
                       "libOSMesa is not installed (" + failures +
                           "); on Debian install libosmesa6, or use SWAN_GL=egl");
    }
    create_ = LoadSymbol<CreateContextAttribsFn>(library_, "OSMesaCreateContextAttribs");
    make_current_ = LoadSymbol<MakeCurrentFn>(library_, "OSMesaMakeCurrent");
    get_current_ = LoadSymbol<GetCurrentContextFn>(library_, "OSMesaGetCurrentContext");
    destroy_ = LoadSymbol<DestroyContextFn>(library_, "OSMesaDestroyContext");
    get_proc_ = LoadSymbol<GetProcAddressFn>(library_, "OSMesaGetProcAddress");
    if (create_ == nullptr || make_current_ == nullptr || get_current_ == nullptr ||
        destroy_ == nullptr || get_proc_ == nullptr) {
      return MakeError(ErrorCode::kUnavailable,
                       "libOSMesa lacks OSMesaCreateContextAttribs (Mesa older than 11.2?)");
    }
    const std::array<int, 13> attribs = {kOsMesaFormat,
                                         kGlRgba,
                                         kOsMesaDepthBits,
                                         24,
                                         kOsMesaStencilBits,
                                         8,
                                         kOsMesaProfile,
                                         kOsMesaCoreProfile,
                                         kOsMesaContextMajorVersion,
                                         3,
                                         kOsMesaContextMinorVersion,
                                         3,
                                         0};
    context_ = create_(attribs.data(), nullptr);
    if (context_ == nullptr) {
      return MakeError(ErrorCode::kUnavailable,
                       "OSMesa refused to create an OpenGL 3.3 core profile context");
    }
    buffer_.assign(static_cast<std::size_t>(kBufferSidePx) * kBufferSidePx * 4, 0);
    return MakeCurrent();
  }

  Expected<void> MakeCurrent() override {
    if (make_current_(context_, buffer_.data(), kGlUnsignedByte, kBufferSidePx, kBufferSidePx) ==
        0) {
      return MakeError(ErrorCode::kUnavailable, "OSMesaMakeCurrent failed");
    }
    return {};
  }

  GlProc GetProcAddress(const char* name) override { return get_proc_(name); }

 private:
  void* library_ = nullptr;
  CreateContextAttribsFn create_ = nullptr;
  MakeCurrentFn make_current_ = nullptr;
  GetCurrentContextFn get_current_ = nullptr;
  DestroyContextFn destroy_ = nullptr;
  GetProcAddressFn get_proc_ = nullptr;
  OsMesaContext context_ = nullptr;
  std::vector<std::uint8_t> buffer_;
};

}  // namespace

Expected<std::unique_ptr<GlPlatform>> CreateOsMesaPlatform() {
  auto platform = std::make_unique<OsMesaPlatform>();
  if (auto opened = platform->Open(); !opened) return tl::unexpected(opened.error());
  return std::unique_ptr<GlPlatform>(std::move(platform));
}

}  // namespace swan::render::internal
