# GL tests of the show renderer, including snapshot tests through the real `swan` binary against
# the references in tests/data/snapshots (see tests/support/image_compare.h for the tolerance and
# for SWAN_UPDATE_SNAPSHOTS=1, which regenerates them).
target_sources(swan_render_gl_tests PRIVATE
  render_cli_test.cc
  show_renderer_test.cc)
target_compile_definitions(swan_render_gl_tests PRIVATE
  SWAN_CLI_PATH="$<TARGET_FILE:swan>"
  SWAN_SNAPSHOT_DIR="${PROJECT_SOURCE_DIR}/tests/data/snapshots"
  SWAN_SNAPSHOT_FAILURE_DIR="${CMAKE_CURRENT_BINARY_DIR}/snapshot_failures")
add_dependencies(swan_render_gl_tests swan)

# What needs no GL (scene evaluation, the synthetic show) runs in the plain render tests.
target_sources(swan_render_tests PRIVATE
  show_scene_test.cc
  synthetic_show_test.cc)
target_link_libraries(swan_render_tests PRIVATE swan_test_fixtures)
