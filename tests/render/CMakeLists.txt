add_executable(swan_render_tests camera_test.cc)
target_link_libraries(swan_render_tests PRIVATE swan_render GTest::gtest GTest::gtest_main)
swan_target_defaults(swan_render_tests)
gtest_discover_tests(swan_render_tests PROPERTIES LABELS render DISCOVERY_TIMEOUT 60)

# Shared fixtures (synthetic shows, image comparison). tests/data may later be added from
# tests/CMakeLists.txt too; the guard keeps one definition.
if(NOT TARGET swan_test_fixtures)
  add_subdirectory(${PROJECT_SOURCE_DIR}/tests/data ${PROJECT_BINARY_DIR}/tests/data)
endif()

# Everything that needs a GL context, in one executable with its own main(): it exits 77 (a CTest
# skip) when no off-screen context can be made. One CTest entry, not one per test case, so that a
# machine without GL reports one skipped test rather than hundreds.
add_executable(swan_render_gl_tests)
target_link_libraries(swan_render_gl_tests PRIVATE swan_render swan_test_fixtures GTest::gtest)
swan_target_defaults(swan_render_gl_tests)
add_subdirectory(gl)
add_subdirectory(show)
add_test(NAME render.gl COMMAND swan_render_gl_tests)
set_tests_properties(render.gl PROPERTIES SKIP_RETURN_CODE 77 LABELS "render;gl" TIMEOUT 600)
add_subdirectory(studio)
