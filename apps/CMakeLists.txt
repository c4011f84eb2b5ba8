# The study runner (sweeps and reports), on top of io and search; a library so tests can drive it.
add_library(study
  sweep.cpp
  generalise.cpp
  report.cpp)
target_include_directories(study PUBLIC $<BUILD_INTERFACE:${PROJECT_SOURCE_DIR}>)
target_link_libraries(study PUBLIC core io search)
synergy_target_warnings(study)

# The synergy command-line tool, on top of every library.
add_executable(synergy
  main.cpp
  cli_common.cpp
  cmd_synthesize.cpp
  cmd_sweep.cpp
  cmd_report.cpp
  cmd_export.cpp
  cmd_archive.cpp
  cmd_replay.cpp
  capture_args.cpp
  cmd_inspect.cpp
  cmd_convert.cpp
  cmd_dataset.cpp
  cmd_fit.cpp)
add_dependencies(synergy synergy_version_header)
target_include_directories(synergy PRIVATE ${PROJECT_SOURCE_DIR} ${SYNERGY_GENERATED_DIR})
target_link_libraries(synergy PRIVATE core io search study CLI11::CLI11)
target_compile_definitions(synergy PRIVATE SYNERGY_SCRIPTS_DIR="${PROJECT_SOURCE_DIR}/scripts")
synergy_target_warnings(synergy)
