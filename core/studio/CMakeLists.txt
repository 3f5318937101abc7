# The studio: scene descriptions, BVH motion capture, procedural subjects and sets (no GL).
target_sources(swan_core PRIVATE
  bird.cc
  bvh.cc
  studio_ground_truth.cc
  horse.cc
  humanoid.cc
  studio_geometry.cc
  studio_resources.cc
  studio_scene.cc
  studio_set.cc
  whale.cc)

# Where studio_resources.cc looks for resources/studio at run time (see studio_resources.h):
# the source tree for builds from a checkout, then the install location.
include(GNUInstallDirs)
# (Source properties are per directory: set them where swan_core is defined.)
set_source_files_properties(${CMAKE_CURRENT_SOURCE_DIR}/studio_resources.cc
  DIRECTORY ${PROJECT_SOURCE_DIR}/core PROPERTIES COMPILE_DEFINITIONS
  "SWAN_SOURCE_RESOURCE_DIR=\"${PROJECT_SOURCE_DIR}/resources\";SWAN_INSTALL_RESOURCE_DIR=\"${CMAKE_INSTALL_FULL_DATADIR}/swan-studio/resources\"")
install(DIRECTORY ${PROJECT_SOURCE_DIR}/resources/studio
        DESTINATION ${CMAKE_INSTALL_DATADIR}/swan-studio/resources)
