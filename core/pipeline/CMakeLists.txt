target_sources(swan_core PRIVATE
  artifact_store.cc
  pipeline.cc
  project.cc
  project_settings.cc
  stage.cc
  standard_stages.cc)
