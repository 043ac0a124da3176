# One executable; each subcommand file adds its subcommands to the CLI11 app (cli/command.h).
add_executable(bikestab
  main.cpp
  command.cpp
  engine_commands.cpp
  serve_command.cpp
  convert_command.cpp
  study_commands.cpp
  turn_commands.cpp
  simulate_command.cpp
)
target_link_libraries(bikestab PRIVATE bikestab::core bikestab::server CLI11::CLI11)
target_compile_definitions(bikestab PRIVATE BIKESTAB_VERSION="${PROJECT_VERSION}")
bikestab_warnings(bikestab)
install(TARGETS bikestab RUNTIME DESTINATION bin)
