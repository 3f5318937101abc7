target_sources(swan_core PRIVATE
  plan_stage.cc)
