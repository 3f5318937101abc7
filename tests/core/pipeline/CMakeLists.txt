target_sources(swan_core_tests PRIVATE pipeline_test.cc project_test.cc)
