target_sources(swan_core_tests PRIVATE
  llm_expander_test.cc
  prompt_spec_test.cc
  rule_expander_test.cc)
