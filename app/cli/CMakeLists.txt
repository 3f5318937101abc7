add_executable(swan
  main.cc
  bench_command.cc
  clip_cache.cc
  clip_project.cc
  commands.cc
  export_commands.cc
  plan_commands.cc
  render_command.cc
  safety_commands.cc
  segment_commands.cc
  show_commands.cc
  simulate_commands.cc
  studio_commands.cc
  terminal_observer.cc
  track_commands.cc)
target_link_libraries(swan PRIVATE swan_app_wiring swan_render CLI11::CLI11)
swan_target_defaults(swan)
install(TARGETS swan RUNTIME DESTINATION bin)
