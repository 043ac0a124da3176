# One executable; each subcommand file registers itself (cli/command.h).
add_executable(bikestab
  main.cpp
  command.cpp
  engine_commands.cpp
  serve_command.cpp
  convert_command.cpp
  study_commands.cpp
)
target_link_libraries(bikestab PRIVATE bikestab::core bikestab::server)
bikestab_warnings(bikestab)
install(TARGETS bikestab RUNTIME DESTINATION bin)
