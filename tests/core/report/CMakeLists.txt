target_sources(swan_core_tests PRIVATE
  flight_metrics_test.cc
  report_stage_test.cc
  report_test.cc)
