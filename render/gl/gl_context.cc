#include "render/gl/gl_context.h"

#include <glad/gl.h>

#include <array>
#include <cstdlib>
#include <string>
#include <utility>
#include <vector>

#include "render/gl/gl_platforms.h"

namespace swan::render {
namespace {

constexpr int kMinGlVersion = 330;
constexpr const char* kProviderEnvVar = "SWAN_GL";

constexpr std::array<std::pair<GlProvider, std::string_view>, 4> kProviderNames = {{
    {GlProvider::kAuto, "auto"},
    {GlProvider::kOsMesa, "osmesa"},
    {GlProvider::kEgl, "egl"},
    {GlProvider::kHost, "host"},
}};

class HostPlatform final : public internal::GlPlatform {
 public:
  HostPlatform(GetProcAddressFn get_proc_address, std::function<bool()> make_current)
      : get_proc_address_(std::move(get_proc_address)), make_current_(std::move(make_current)) {}

  Expected<void> MakeCurrent() override {
    if (make_current_ && !make_current_()) {
      return MakeError(ErrorCode::kUnavailable, "the host could not make its GL context current");
    }
    return {};
  }
  GlProc GetProcAddress(const char* name) override { return get_proc_address_(name); }

 private:
  GetProcAddressFn get_proc_address_;
  std::function<bool()> make_current_;
};

GLADapiproc LoadThroughPlatform(void* platform, const char* name) {
  return static_cast<internal::GlPlatform*>(platform)->GetProcAddress(name);
}

std::string GlString(const GladGLContext& gl, GLenum name) {
  const GLubyte* text = gl.GetString(name);
  return text == nullptr ? std::string() : std::string(reinterpret_cast<const char*>(text));
}

Expected<std::unique_ptr<internal::GlPlatform>> CreatePlatform(GlProvider provider) {
  return provider == GlProvider::kOsMesa ? internal::CreateOsMesaPlatform()
                                         : internal::CreateEglPlatform();
}

}  // namespace

std::string_view GlProviderName(GlProvider provider) {
  for (const auto& [value, name] : kProviderNames) {
    if (value == provider) return name;
  }
  return "unknown";
}

Expected<GlProvider> ParseGlProvider(std::string_view name) {
  for (const auto& [value, provider_name] : kProviderNames) {
    if (provider_name == name && value != GlProvider::kHost) return value;
  }
  return MakeError(ErrorCode::kInvalidArgument, "unknown GL provider \"" + std::string(name) +
                                                    "\"; valid providers are: auto, osmesa, egl");
}

GlContext::GlContext(GlProvider provider, std::unique_ptr<internal::GlPlatform> platform)
    : provider_(provider), platform_(std::move(platform)) {}

GlContext::~GlContext() {
  // The function table goes first; the platform then destroys the context it owns.
  gl_.reset();
  platform_.reset();
}

Expected<std::unique_ptr<GlContext>> GlContext::CreateOffscreen(GlProvider preference) {
  if (preference == GlProvider::kHost) {
    return MakeError(ErrorCode::kInvalidArgument,
                     "CreateOffscreen cannot make a host context; use GlContext::WrapHost");
  }
  std::string source;
  if (preference == GlProvider::kAuto) {
    const char* env = std::getenv(kProviderEnvVar);
    if (env != nullptr && *env != '\0') {
      auto parsed = ParseGlProvider(env);
      if (!parsed) return tl::unexpected(parsed.error().WithContext(kProviderEnvVar));
      preference = *parsed;
      if (preference != GlProvider::kAuto) source = std::string(" (from ") + kProviderEnvVar + ")";
    }
  }
  std::vector<GlProvider> candidates;
  if (preference == GlProvider::kAuto) {
    candidates = {GlProvider::kOsMesa, GlProvider::kEgl};
  } else {
    candidates = {preference};
  }

  std::string failures;
  for (GlProvider candidate : candidates) {
    auto platform = CreatePlatform(candidate);
    Error why;
    if (platform) {
      std::unique_ptr<GlContext> context(new GlContext(candidate, std::move(*platform)));
      auto loaded = context->Load();
      if (loaded) return context;
      why = loaded.error();
    } else {
      why = platform.error();
    }
    failures += std::string(failures.empty() ? "" : "; ") + std::string(GlProviderName(candidate)) +
                ": " + why.message;
  }
  return MakeError(
      ErrorCode::kUnavailable,
      "no off-screen OpenGL 3.3 context could be created (tried " + failures + ")" + source);
}

Expected<std::unique_ptr<GlContext>> GlContext::WrapHost(GetProcAddressFn get_proc_address,
                                                         std::function<bool()> make_current) {
  if (!get_proc_address) {
    return MakeError(ErrorCode::kInvalidArgument, "WrapHost needs a GetProcAddress function");
  }
  std::unique_ptr<GlContext> context(new GlContext(
      GlProvider::kHost,
      std::make_unique<HostPlatform>(std::move(get_proc_address), std::move(make_current))));
  if (auto loaded = context->Load(); !loaded) {
    return tl::unexpected(loaded.error().WithContext("host GL context"));
  }
  return context;
}

Expected<void> GlContext::MakeCurrent() { return platform_->MakeCurrent(); }

Expected<void> GlContext::Load() {
  gl_ = std::make_unique<GladGLContext>();
  const int version = gladLoadGLContextUserPtr(gl_.get(), LoadThroughPlatform, platform_.get());
  if (version == 0) {
    return MakeError(ErrorCode::kUnavailable,
                     "could not load OpenGL entry points (is a context current?)");
  }
  gl_version_ = GLAD_VERSION_MAJOR(version) * 100 + GLAD_VERSION_MINOR(version) * 10;
  renderer_ = GlString(*gl_, GL_RENDERER);
  version_ = GlString(*gl_, GL_VERSION);
  if (gl_version_ < kMinGlVersion) {
    return MakeError(ErrorCode::kUnavailable, "the context offers OpenGL " + version_ + " on " +
                                                  renderer_ + "; OpenGL 3.3 core is required");
  }
  return {};
}

}  // namespace swan::render
