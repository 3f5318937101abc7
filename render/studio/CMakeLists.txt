target_sources(swan_render PRIVATE studio_renderer.cc)
