target_sources(swan_core_tests PRIVATE
  drone_track_test.cc
  mask_sequence_test.cc
  piecewise_polynomial_test.cc
  safety_certificate_test.cc
  show_test.cc
  track_set_test.cc
  video_test.cc)
target_sources(swan_core_tests PRIVATE vehicle_preset_test.cc)
