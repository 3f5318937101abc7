# swan-studio: the desktop authoring application (core + render + ui).
add_executable(swan-studio main.cc)
target_link_libraries(swan-studio PRIVATE swan_ui swan_app_wiring)
target_compile_definitions(swan-studio PRIVATE SWAN_VERSION="${PROJECT_VERSION}")
swan_target_defaults(swan-studio)
install(TARGETS swan-studio RUNTIME DESTINATION bin)
