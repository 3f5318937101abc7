target_sources(swan_core_tests PRIVATE verify_test.cc)
