# The synergy command-line tool, on top of every library: one cmd_<name>.cpp per subcommand.
add_executable(synergy
  main.cpp
  cli_common.cpp
  capture_args.cpp
  cmd_synthesize.cpp
  cmd_sweep.cpp
  cmd_report.cpp
  cmd_export.cpp
  cmd_archive.cpp
  cmd_replay.cpp
  cmd_inspect.cpp
  cmd_convert.cpp
  cmd_dataset.cpp
  cmd_fit.cpp
  cmd_options.cpp)
target_include_directories(synergy PRIVATE ${PROJECT_SOURCE_DIR})
target_link_libraries(synergy PRIVATE core io prep search study CLI11::CLI11 nlohmann_json::nlohmann_json)
target_compile_definitions(synergy PRIVATE SYNERGY_SCRIPTS_DIR="${PROJECT_SOURCE_DIR}/scripts")
synergy_target_warnings(synergy)
