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
  cmd_options.cpp
  cmd_view.cpp)
target_include_directories(synergy PRIVATE ${PROJECT_SOURCE_DIR})
target_link_libraries(synergy PRIVATE core io archive prep search study cluster CLI11::CLI11 nlohmann_json::nlohmann_json)
# Where `report --plots` finds scripts/plot_results.py (apps/cmd_report.cpp): installed, at this path
# relative to the executable's folder (bin -> share/synergy/scripts, computed from the install dirs
# so a relocated prefix still works); in the build tree, the source tree's scripts/. Only
# cmd_report.cpp needs them.
file(RELATIVE_PATH _scripts_from_bin ${CMAKE_INSTALL_FULL_BINDIR} ${SYNERGY_INSTALL_FULL_SCRIPTSDIR})
set_property(SOURCE cmd_report.cpp APPEND PROPERTY COMPILE_DEFINITIONS
  SYNERGY_SCRIPTS_FROM_BINDIR="${_scripts_from_bin}"
  SYNERGY_SOURCE_SCRIPTS_DIR="${PROJECT_SOURCE_DIR}/scripts")
# Where `view` finds the viewer bundle (apps/cmd_view.cpp): installed, share/synergy/viewer relative
# to bin; in the build tree, the bundle viewer/CMakeLists.txt builds.
file(RELATIVE_PATH _viewer_from_bin ${CMAKE_INSTALL_FULL_BINDIR} ${SYNERGY_INSTALL_FULL_VIEWERDIR})
set_property(SOURCE cmd_view.cpp APPEND PROPERTY COMPILE_DEFINITIONS
  SYNERGY_VIEWER_FROM_BINDIR="${_viewer_from_bin}"
  SYNERGY_BUILD_VIEWER_DIR="${SYNERGY_VIEWER_BUILD_DIR}")
if(TARGET synergy_viewer)
  add_dependencies(synergy synergy_viewer)
endif()
synergy_target_warnings(synergy)
