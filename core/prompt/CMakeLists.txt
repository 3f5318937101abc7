target_sources(swan_core PRIVATE
  llm_expander.cc
  prompt_spec.cc
  prompt_stage.cc
  rule_expander.cc)
