target_sources(swan_core PRIVATE
  safety_stage.cc)
add_subdirectory(verify)
