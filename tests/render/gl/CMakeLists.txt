target_sources(swan_render_gl_tests PRIVATE
  framebuffer_test.cc
  gl_context_test.cc
  gl_test_main.cc)
