target_sources(swan_core PRIVATE
  atomic_file.cc
  diagnostic.cc
  error.cc
  hash.cc
  log.cc
  npy.cc
  params.cc
  progress.cc
  resources.cc
  rng.cc)
set_property(SOURCE resources.cc TARGET_DIRECTORY swan_core APPEND PROPERTY COMPILE_DEFINITIONS
  SWAN_SOURCE_RESOURCE_DIR="${PROJECT_SOURCE_DIR}/resources"
  SWAN_INSTALL_RESOURCE_DIR="${CMAKE_INSTALL_PREFIX}/share/swan-studio/resources")
