target_sources(swan_core PRIVATE
  segment_stage.cc)
