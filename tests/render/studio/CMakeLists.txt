# Studio GL tests run inside swan_render_gl_tests (tests/render/CMakeLists.txt), which exits 77
# when no GL context can be made. Snapshot references live in tests/data/snapshots/studio; failed
# comparisons write actual and diff images to the build tree (see tests/support/image_compare.h).
if(TARGET swan_render_gl_tests)
  target_sources(swan_render_gl_tests PRIVATE studio_model_render_test.cc studio_renderer_test.cc)
  target_compile_definitions(swan_render_gl_tests PRIVATE
    SWAN_STUDIO_SNAPSHOT_DIR="${PROJECT_SOURCE_DIR}/tests/data/snapshots/studio"
    SWAN_STUDIO_SNAPSHOT_FAILURE_DIR="${CMAKE_CURRENT_BINARY_DIR}/snapshot_failures")
endif()

# A developer tool: renders studio clips to PNGs and contact sheets, and times rendering.
add_executable(swan_studio_preview studio_preview_main.cc)
target_link_libraries(swan_studio_preview PRIVATE swan_render)
swan_target_defaults(swan_studio_preview)
