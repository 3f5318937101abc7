#include "render/gl/gl_context.h"

#include <glad/gl.h>
#include <gtest/gtest.h>
#include <stdlib.h>

#include <optional>
#include <string>

#include "render/gl/framebuffer.h"
#include "tests/render/gl/gl_test_env.h"

namespace swan::render {
namespace {

// Sets an environment variable for one scope and restores the previous value.
class ScopedEnv {
 public:
  ScopedEnv(const char* name, const char* value) : name_(name) {
    if (const char* old = std::getenv(name)) old_ = old;
    ::setenv(name, value, 1);
  }
  ~ScopedEnv() {
    if (old_) {
      ::setenv(name_, old_->c_str(), 1);
    } else {
      ::unsetenv(name_);
    }
  }
  ScopedEnv(const ScopedEnv&) = delete;
  ScopedEnv& operator=(const ScopedEnv&) = delete;

 private:
  const char* name_;
  std::optional<std::string> old_;
};

// Clears a small framebuffer to a known colour through `context` and checks the pixels.
void ExpectContextClearsAFramebuffer(GlContext& context) {
  ASSERT_TRUE(context.MakeCurrent());
  auto fb = Framebuffer::Create(context, 8, 4);
  ASSERT_TRUE(fb) << fb.error().message;
  fb->Clear(1.0F, 0.5F, 0.0F, 1.0F);
  auto image = fb->ReadColour();
  ASSERT_TRUE(image) << image.error().message;
  const cv::Vec3b bgr = image->at<cv::Vec3b>(2, 5);
  EXPECT_EQ(bgr[0], 0);
  EXPECT_NEAR(bgr[1], 128, 1);
  EXPECT_EQ(bgr[2], 255);
}

TEST(GlContext, TheSharedTestContextIsAtLeastOpenGl33WithARendererName) {
  GlContext& context = testing::TestGlContext();
  EXPECT_GE(context.GlVersion(), 330);
  EXPECT_FALSE(context.RendererString().empty());
  EXPECT_NE(context.ProviderName(), "auto");
}

TEST(GlContext, ProviderNamesRoundTripAndUnknownNamesListTheValidOnes) {
  for (GlProvider p : {GlProvider::kAuto, GlProvider::kOsMesa, GlProvider::kEgl}) {
    auto parsed = ParseGlProvider(GlProviderName(p));
    ASSERT_TRUE(parsed);
    EXPECT_EQ(*parsed, p);
  }
  auto bad = ParseGlProvider("vulkan");
  ASSERT_FALSE(bad);
  EXPECT_EQ(bad.error().code, ErrorCode::kInvalidArgument);
  EXPECT_NE(bad.error().message.find("osmesa, egl"), std::string::npos) << bad.error().message;
}

TEST(GlContext, AnUnknownSwanGlValueIsAnInvalidArgumentNamingTheVariable) {
  ScopedEnv env("SWAN_GL", "glide");
  auto context = GlContext::CreateOffscreen();
  ASSERT_FALSE(context);
  EXPECT_EQ(context.error().code, ErrorCode::kInvalidArgument);
  EXPECT_NE(context.error().message.find("SWAN_GL"), std::string::npos);
  ASSERT_TRUE(testing::TestGlContext().MakeCurrent());
}

TEST(GlContext, EachOffscreenProviderEitherWorksOrSaysWhyNot) {
  for (GlProvider provider : {GlProvider::kOsMesa, GlProvider::kEgl}) {
    SCOPED_TRACE(std::string(GlProviderName(provider)));
    auto context = GlContext::CreateOffscreen(provider);
    if (!context) {
      EXPECT_EQ(context.error().code, ErrorCode::kUnavailable);
      EXPECT_NE(context.error().message.find(GlProviderName(provider)), std::string::npos)
          << context.error().message;
      continue;
    }
    EXPECT_EQ((*context)->Provider(), provider);
    ExpectContextClearsAFramebuffer(**context);
  }
  ASSERT_TRUE(testing::TestGlContext().MakeCurrent());
}

TEST(GlContext, SwanGlSelectsTheProviderForAuto) {
  for (const char* name : {"osmesa", "egl"}) {
    ScopedEnv env("SWAN_GL", name);
    auto context = GlContext::CreateOffscreen();
    if (context) {
      EXPECT_EQ((*context)->ProviderName(), name);
    } else {
      EXPECT_NE(context.error().message.find(std::string(name) + ":"), std::string::npos)
          << context.error().message;
      EXPECT_EQ(context.error().message.find(name == std::string("osmesa") ? "egl:" : "osmesa:"),
                std::string::npos)
          << "only the requested provider is tried: " << context.error().message;
    }
  }
  ASSERT_TRUE(testing::TestGlContext().MakeCurrent());
}

TEST(GlContext, WrapHostLoadsTheCurrentContextThroughTheGivenFunction) {
  GlContext& shared = testing::TestGlContext();
  ASSERT_TRUE(shared.MakeCurrent());
  int lookups = 0;
  int make_current_calls = 0;
  // The "host" here is the shared off-screen context: its loader stands in for Qt's.
  auto host = GlContext::WrapHost(
      [&lookups, &shared](const char* name) {
        ++lookups;
        return shared.GetProcAddress(name);
      },
      [&make_current_calls, &shared] {
        ++make_current_calls;
        return static_cast<bool>(shared.MakeCurrent());
      });
  ASSERT_TRUE(host) << host.error().message;
  EXPECT_GT(lookups, 100);
  EXPECT_EQ((*host)->ProviderName(), "host");
  EXPECT_EQ((*host)->RendererString(), shared.RendererString());
  ASSERT_TRUE((*host)->MakeCurrent());
  EXPECT_EQ(make_current_calls, 1);
  ExpectContextClearsAFramebuffer(**host);
}

TEST(GlContext, WrapHostWithoutALoaderIsAnInvalidArgument) {
  auto host = GlContext::WrapHost(GetProcAddressFn());
  ASSERT_FALSE(host);
  EXPECT_EQ(host.error().code, ErrorCode::kInvalidArgument);
}

TEST(GlContext, WrapHostFailsCleanlyWhenTheLoaderFindsNothing) {
  auto host = GlContext::WrapHost([](const char*) -> GlProc { return nullptr; });
  ASSERT_FALSE(host);
  EXPECT_EQ(host.error().code, ErrorCode::kUnavailable);
}

}  // namespace
}  // namespace swan::render
