target_sources(swan_core_tests PRIVATE
  point_ops_test.cc
  synthetic_clip.cc
  tracker_test.cc
  metrics_test.cc)
