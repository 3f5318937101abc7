find_package(ZLIB REQUIRED)
target_link_libraries(swan_core PRIVATE ZLIB::ZLIB)
target_sources(swan_core PRIVATE
  crazyflie_format.cc
  export.cc
  export_stage.cc
  light_program.cc
  trajectory_fit.cc
  zip.cc)
# The verifier lands with issue 8 (core/safety/verify); until then the export has no default
# verifier and fails closed.
if(EXISTS ${PROJECT_SOURCE_DIR}/core/safety/verify/verify.h)
  target_sources(swan_core PRIVATE default_verifier.cc)
else()
  target_sources(swan_core PRIVATE default_verifier_missing.cc)
endif()
