target_sources(swan_core_tests PRIVATE
  flight_log_test.cc
  quadrotor_test.cc
  simulate_test.cc)
