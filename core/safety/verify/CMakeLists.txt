target_sources(swan_core PRIVATE taylor.cc verify.cc)
