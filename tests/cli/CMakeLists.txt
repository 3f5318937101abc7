add_executable(swan_cli_tests cli_test.cc studio_cli_test.cc)
target_sources(swan_cli_tests PRIVATE safety_cli_test.cc)
target_link_libraries(swan_cli_tests PRIVATE swan_core GTest::gtest GTest::gtest_main)
target_compile_definitions(swan_cli_tests PRIVATE SWAN_CLI_PATH="$<TARGET_FILE:swan>")
add_dependencies(swan_cli_tests swan)
swan_target_defaults(swan_cli_tests)
gtest_discover_tests(swan_cli_tests PROPERTIES LABELS cli DISCOVERY_TIMEOUT 60)
target_sources(swan_cli_tests PRIVATE plan_cli_test.cc)
target_sources(swan_cli_tests PRIVATE track_cli_test.cc)
target_sources(swan_cli_tests PRIVATE simulate_bench_test.cc)
target_sources(swan_cli_tests PRIVATE export_cli_test.cc)
target_sources(swan_cli_tests PRIVATE segment_cli_test.cc)
target_sources(swan_cli_tests PRIVATE report_cli_test.cc)
target_sources(swan_cli_tests PRIVATE verify_test.cc)
target_link_libraries(swan_cli_tests PRIVATE swan_test_fixtures)

# report.html of a small project rendered by headless Chromium (Debian `chromium`), checked for
# drawn charts. Its own main() exits 77 (a skip) where no Chromium is installed. The screenshot
# stays in the build tree: tests/cli/report_screenshot.png.
add_executable(swan_report_screenshot_test report_screenshot_test.cc)
target_link_libraries(swan_report_screenshot_test PRIVATE swan_core GTest::gtest)
target_compile_definitions(swan_report_screenshot_test PRIVATE SWAN_CLI_PATH="$<TARGET_FILE:swan>")
add_dependencies(swan_report_screenshot_test swan)
swan_target_defaults(swan_report_screenshot_test)
add_test(NAME cli.report_screenshot COMMAND swan_report_screenshot_test
         WORKING_DIRECTORY ${CMAKE_CURRENT_BINARY_DIR})
set_tests_properties(cli.report_screenshot PROPERTIES SKIP_RETURN_CODE 77 LABELS cli TIMEOUT 300)
