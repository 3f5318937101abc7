target_sources(swan_render PRIVATE
  show_renderer.cc
  show_scene.cc
  synthetic_show.cc)
