# DESIGN.md §2: dependencies point one way, core <- render <- ui <- app.
set(_check ${CMAKE_CURRENT_SOURCE_DIR}/check_layering.cmake)
add_test(NAME layering.core_has_no_qt_or_gl
         COMMAND ${CMAKE_COMMAND} -DROOT=${PROJECT_SOURCE_DIR}/core -DFORBID=qt,gl,render,ui,app
                 -P ${_check})
add_test(NAME layering.render_has_no_qt_or_ui
         COMMAND ${CMAKE_COMMAND} -DROOT=${PROJECT_SOURCE_DIR}/render -DFORBID=qt,ui,app -P ${_check})
add_test(NAME layering.ui_does_not_include_app
         COMMAND ${CMAKE_COMMAND} -DROOT=${PROJECT_SOURCE_DIR}/ui -DFORBID=app -P ${_check})
# The checker must be able to fail: a fixture tree with a forbidden include.
add_test(NAME layering.checker_rejects_a_qt_include_in_a_fixture
         COMMAND ${CMAKE_COMMAND} -DROOT=${CMAKE_CURRENT_SOURCE_DIR}/fixture_bad_core
                 -DFORBID=qt,gl -P ${_check})
set_tests_properties(layering.checker_rejects_a_qt_include_in_a_fixture PROPERTIES WILL_FAIL TRUE)
set_tests_properties(layering.core_has_no_qt_or_gl layering.render_has_no_qt_or_ui
                     layering.ui_does_not_include_app
                     layering.checker_rejects_a_qt_include_in_a_fixture
                     PROPERTIES LABELS layering)
