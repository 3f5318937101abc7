add_subdirectory(verify)
target_sources(swan_core_tests PRIVATE
  horizon_model_test.cc
  ipopt_comparison_test.cc
  neighbour_search_test.cc
  safety_filter_test.cc)
