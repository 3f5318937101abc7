target_sources(swan_core_tests PRIVATE
  background_plate_test.cc
  classical_test.cc
  color_model_test.cc
  mask_ops_test.cc
  metrics_test.cc
  segment_stage_test.cc
  set_motion_test.cc
  synthetic_clip.h
  temporal_test.cc)
