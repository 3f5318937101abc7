# The tracker needs OpenCV's video module (DIS, pyramidal Lucas-Kanade) and the contrib optflow
# module (RLOF), and nanoflann (header-only) for neighbour queries.
find_package(OpenCV 4.6 REQUIRED COMPONENTS video optflow)
find_path(SWAN_NANOFLANN_INCLUDE nanoflann.hpp REQUIRED)
target_include_directories(swan_core PRIVATE ${SWAN_NANOFLANN_INCLUDE})
target_link_libraries(swan_core PRIVATE opencv_video opencv_optflow)
target_sources(swan_core PRIVATE
  flow.cc
  metrics.cc
  point_ops.cc
  track_stage.cc
  tracker.cc)
