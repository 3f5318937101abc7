target_sources(swan_core PRIVATE
  simulate_stage.cc)
