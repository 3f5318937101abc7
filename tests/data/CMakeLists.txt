# Fixture generators and test helpers shared by test executables: deterministic synthetic shows
# (synthetic_show.h) and snapshot image comparison (tests/support/image_compare.h).
add_library(swan_test_fixtures STATIC
  synthetic_show.cc
  ${PROJECT_SOURCE_DIR}/tests/support/image_compare.cc)
target_link_libraries(swan_test_fixtures PUBLIC swan_render swan_core GTest::gtest)
swan_target_defaults(swan_test_fixtures)
