find_package(ZLIB REQUIRED)
target_link_libraries(swan_core PRIVATE ZLIB::ZLIB)
target_sources(swan_core PRIVATE
  crazyflie_format.cc
  default_verifier.cc
  export.cc
  export_stage.cc
  light_program.cc
  trajectory_fit.cc
  zip.cc)
