# swan_render: preview rendering. Depends on swan_core (and, with the GL renderer, on OpenGL);
# never on Qt. For now it holds the GL-free camera mathematics.
add_library(swan_render STATIC camera.cc)
target_link_libraries(swan_render PUBLIC swan_core)
swan_target_defaults(swan_render)
add_subdirectory(studio)
