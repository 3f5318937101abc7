add_executable(swan main.cc bench_command.cc commands.cc render_command.cc terminal_observer.cc)
target_link_libraries(swan PRIVATE swan_app_wiring swan_render CLI11::CLI11)
swan_target_defaults(swan)
install(TARGETS swan RUNTIME DESTINATION bin)
