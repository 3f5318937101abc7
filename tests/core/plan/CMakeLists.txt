target_sources(swan_core_tests PRIVATE
  allocation_test.cc
  hungarian_test.cc
  led_colour_test.cc
  plan_stage_test.cc
  quintic_test.cc
  show_planner_test.cc
  smoothing_spline_test.cc
  time_warp_test.cc)
