# The Ipopt reference solve (coinor-libipopt-dev, MUMPS) for tests and `swan bench safety`.
find_package(PkgConfig REQUIRED)
pkg_check_modules(IPOPT REQUIRED IMPORTED_TARGET ipopt)
target_link_libraries(swan_core PRIVATE PkgConfig::IPOPT)

target_sources(swan_core PRIVATE
  cubic_fit.cc
  drone_solver.cc
  horizon_model.cc
  ipopt_reference.cc
  neighbour_search.cc
  safety_filter.cc
  synthetic_plans.cc
  safety_stage.cc)
add_subdirectory(verify)
