target_sources(swan_core PRIVATE
  export_stage.cc)
