target_sources(swan_core PRIVATE
  report_stage.cc)
