# libFuzzer targets for every export decoder. Only with clang (-fsanitize=fuzzer) and
# -DSWAN_BUILD_FUZZERS=ON; run e.g. `build/fuzz/tests/fuzz/fuzz_compressed -max_total_time=60`.
# The same bodies run under g++ in swan_core_tests (ExportDecoderFuzzTest).
if(NOT CMAKE_CXX_COMPILER_ID MATCHES "Clang")
  message(WARNING "SWAN_BUILD_FUZZERS needs clang (libFuzzer); no fuzz targets are built")
  return()
endif()
foreach(target poly4d compressed light_program stock_led_schedule base64 zip skyc crazyswarm2_csv
               sample_csv)
  add_executable(fuzz_${target} fuzz_${target}.cc)
  target_link_libraries(fuzz_${target} PRIVATE swan_core)
  target_compile_options(fuzz_${target} PRIVATE -fsanitize=fuzzer,address,undefined)
  target_link_options(fuzz_${target} PRIVATE -fsanitize=fuzzer,address,undefined)
  swan_target_defaults(fuzz_${target})
endforeach()
