find_package(benchmark REQUIRED)
add_executable(swan_core_bench core_bench.cc)
target_link_libraries(swan_core_bench PRIVATE swan_core benchmark::benchmark benchmark::benchmark_main)
swan_target_defaults(swan_core_bench)
