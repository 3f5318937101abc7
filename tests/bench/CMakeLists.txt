find_package(benchmark REQUIRED)
add_executable(swan_core_bench core_bench.cc)
target_link_libraries(swan_core_bench PRIVATE swan_core benchmark::benchmark benchmark::benchmark_main)
swan_target_defaults(swan_core_bench)

# swan_studio_bench: the authoring window's redraw, load and event-loop figures on the real
# widgets; a Qt program run under xvfb-run by hand (see its header), not by CTest.
if(SWAN_BUILD_GUI)
  add_executable(swan_studio_bench studio_view_bench.cc)
  target_link_libraries(swan_studio_bench PRIVATE swan_ui)
  swan_target_defaults(swan_studio_bench)
endif()
