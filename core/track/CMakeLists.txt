target_sources(swan_core PRIVATE
  track_stage.cc)
