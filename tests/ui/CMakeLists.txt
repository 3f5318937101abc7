# swan_ui_tests: QtTest suites for the view-models, widgets and the main window. They need a real
# X server (QOpenGLWidget does not work on Qt's offscreen platform, DESIGN.md §7), so CTest runs
# them under xvfb-run and reports a skip (exit 77) where it is not installed.
set(CMAKE_AUTOMOC ON)

add_executable(swan_ui_tests
  main_window_test.cc
  param_form_test.cc
  pipeline_runner_test.cc
  project_session_test.cc
  qt_adapter_test.cc
  show_timeline_test.cc
  stage_list_model_test.cc
  ui_test_main.cc
  test_registry.h
  ui_tests.h
  workflow_test.cc)
# swan_test_fixtures: the snapshot comparison (tests/support/image_compare.h) and its tolerance.
if(NOT TARGET swan_test_fixtures)
  add_subdirectory(${PROJECT_SOURCE_DIR}/tests/data ${PROJECT_BINARY_DIR}/tests/data)
endif()
target_link_libraries(swan_ui_tests PRIVATE swan_ui swan_app_wiring swan_test_fixtures Qt6::Test)
# The workflow test compares the window with the real `swan render` and `swan export`, and writes
# its screenshots to the build tree (and, with SWAN_UPDATE_SNAPSHOTS=1, to tests/data/ui).
target_compile_definitions(swan_ui_tests PRIVATE
  SWAN_CLI_PATH="$<TARGET_FILE:swan>"
  SWAN_UI_SCREENSHOT_DIR="${PROJECT_SOURCE_DIR}/tests/data/ui"
  SWAN_UI_SCREENSHOT_OUT="${CMAKE_CURRENT_BINARY_DIR}/screenshots")
add_dependencies(swan_ui_tests swan)
swan_target_defaults(swan_ui_tests)

find_program(XVFB_RUN xvfb-run)
if(XVFB_RUN)
  add_test(NAME ui.main_window
           COMMAND ${XVFB_RUN} -a -s "-screen 0 1280x1024x24" $<TARGET_FILE:swan_ui_tests>)
else()
  add_test(NAME ui.main_window
           COMMAND sh -c "echo 'xvfb-run not found: skipping the GUI tests'; exit 77")
endif()
set_tests_properties(ui.main_window PROPERTIES SKIP_RETURN_CODE 77 LABELS ui TIMEOUT 300)
