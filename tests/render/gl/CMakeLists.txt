target_sources(swan_render_gl_tests PRIVATE
  framebuffer_test.cc
  gl_context_test.cc
  gl_test_main.cc)

# A developer tool, not a test (excluded from `all`): times colour read-back at a given size, the
# per-call allocation of the former Framebuffer::ReadColour against the reused buffers of the
# current one. `ninja -C build/h readback_timing && build/h/tests/render/gl/readback_timing 2560 1440`
add_executable(readback_timing EXCLUDE_FROM_ALL readback_timing_main.cc)
target_link_libraries(readback_timing PRIVATE swan_render)
swan_target_defaults(readback_timing)
