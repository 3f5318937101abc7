# swan_core: the headless core. Depends on std, Eigen, OpenCV (no highgui), LEMON, Ipopt,
# SuiteSparse, nanoflann, TBB, curl; never on Qt or GL (tests/layering checks this).
add_library(swan_core STATIC)
target_include_directories(swan_core PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(swan_core
  PUBLIC Eigen3::Eigen nlohmann_json::nlohmann_json tl::expected TBB::tbb
         opencv_core opencv_imgproc opencv_imgcodecs
  PRIVATE PkgConfig::XXHASH CURL::libcurl Threads::Threads)
swan_target_defaults(swan_core)

add_subdirectory(common)
add_subdirectory(model)
add_subdirectory(media)
add_subdirectory(net)
add_subdirectory(pipeline)
add_subdirectory(prompt)
add_subdirectory(studio)
add_subdirectory(video)
add_subdirectory(segment)
add_subdirectory(track)
add_subdirectory(plan)
add_subdirectory(safety)
add_subdirectory(simulate)
add_subdirectory(report)
add_subdirectory(export)
