add_executable(swan main.cc commands.cc terminal_observer.cc)
target_link_libraries(swan PRIVATE swan_app_wiring CLI11::CLI11)
swan_target_defaults(swan)
install(TARGETS swan RUNTIME DESTINATION bin)
