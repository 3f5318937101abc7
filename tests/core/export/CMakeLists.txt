target_sources(swan_core_tests PRIVATE
  crazyflie_format_test.cc
  decoder_fuzz_test.cc
  export_stage_test.cc
  export_test.cc
  light_program_test.cc
  trajectory_fit_test.cc
  zip_test.cc)
