// The GL context shared by the tests of swan_render_gl_tests. gl_test_main.cc creates it before
// any test runs (exiting 77, a CTest skip, when no off-screen context can be made) and keeps it
// current on the main thread; tests that make their own contexts must call MakeCurrent() on this
// one again before they return.
#pragma once

#include "render/gl/gl_context.h"

namespace swan::testing {

render::GlContext& TestGlContext();

}  // namespace swan::testing
