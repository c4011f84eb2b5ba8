# The synergy command-line tool, on top of every library.
add_executable(synergy
  main.cpp
  cli_common.cpp
  cmd_synthesize.cpp)
add_dependencies(synergy synergy_version_header)
target_include_directories(synergy PRIVATE ${PROJECT_SOURCE_DIR} ${SYNERGY_GENERATED_DIR})
target_link_libraries(synergy PRIVATE core io search CLI11::CLI11)
synergy_target_warnings(synergy)
