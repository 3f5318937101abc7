// main() of swan_render_gl_tests: a GL context first, then the tests.
#include <gtest/gtest.h>

#include <cstdio>
#include <memory>

#include "tests/render/gl/gl_test_env.h"

namespace swan::testing {
namespace {

// CTest's SKIP_RETURN_CODE for this executable (tests/render/CMakeLists.txt).
constexpr int kSkipExitCode = 77;

std::unique_ptr<render::GlContext>& ContextSlot() {
  static std::unique_ptr<render::GlContext> context;
  return context;
}

}  // namespace

render::GlContext& TestGlContext() { return *ContextSlot(); }

}  // namespace swan::testing

int main(int argc, char** argv) {
  ::testing::InitGoogleTest(&argc, argv);
  auto context = swan::render::GlContext::CreateOffscreen();
  if (!context) {
    std::fprintf(stderr, "skipping the GL tests: %s\n", context.error().message.c_str());
    return swan::testing::kSkipExitCode;
  }
  std::fprintf(stderr, "GL tests on %s: %s, OpenGL %s\n",
               std::string((*context)->ProviderName()).c_str(),
               (*context)->RendererString().c_str(), (*context)->VersionString().c_str());
  swan::testing::ContextSlot() = std::move(*context);
  const int status = RUN_ALL_TESTS();
  swan::testing::ContextSlot().reset();
  return status;
}
