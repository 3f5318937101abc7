target_sources(swan_core PRIVATE)
