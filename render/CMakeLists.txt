# swan_render: preview rendering with OpenGL 3.3 core (DESIGN.md §6). Depends on swan_core and on
# a build-time generated GL loader; never on Qt, and never links libGL (render/gl/gl_context.h).
add_library(swan_render STATIC camera.cc)
target_link_libraries(swan_render PUBLIC swan_core)
swan_target_defaults(swan_render)
add_subdirectory(gl)
add_subdirectory(show)
add_subdirectory(studio)
