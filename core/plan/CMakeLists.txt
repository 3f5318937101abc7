target_sources(swan_core PRIVATE
  allocation.cc
  conflict_index.cc
  formation_cleanup.cc
  hungarian.cc
  led_colour.cc
  min_cost_flow.cc
  plan_stage.cc
  quintic.cc
  show_planner.cc
  smoothing_spline.cc
  synthetic_tracks.cc
  time_warp.cc)

# LEMON 1.3 does not build as C++20; its one translation unit is C++17 (the later -std wins).
# GCC 12 at -O2 reports a false maybe-uninitialized inside LEMON's SmartDigraph::addNode.
set_source_files_properties(min_cost_flow.cc TARGET_DIRECTORY swan_core
                            PROPERTIES COMPILE_OPTIONS "-std=c++17;-Wno-maybe-uninitialized")
find_library(SWAN_LEMON_LIBRARY NAMES lemon emon)
if(SWAN_LEMON_LIBRARY)
  target_link_libraries(swan_core PRIVATE ${SWAN_LEMON_LIBRARY})
endif()
