target_sources(swan_render PRIVATE)
