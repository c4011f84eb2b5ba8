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
  cmd_view.cpp
  plugins.cpp)
target_include_directories(synergy PRIVATE ${PROJECT_SOURCE_DIR})
target_link_libraries(synergy PRIVATE core io archive prep search study cluster CLI11::CLI11 nlohmann_json::nlohmann_json
                                      ${CMAKE_DL_LIBS})

# Plug-ins (apps/plugins.hpp, docs/extending.md "Plug-ins"): a plug-in links no synergy library; its
# synergy symbols resolve against this executable, so it registers into the tool's registries
# (libraries linked into the plug-in would bring registries of their own). The tool therefore
# exports its symbols (ENABLE_EXPORTS: -rdynamic) and holds every object of the public layers, not
# only those its own code calls (their objects as sources: the archives then add nothing).
set_target_properties(synergy PROPERTIES ENABLE_EXPORTS ON)
foreach(_layer core io archive prep search study)
  target_sources(synergy PRIVATE $<TARGET_OBJECTS:${_layer}>)
endforeach()
# What a plug-in compiles against: synergy's headers and those their interfaces include (Eigen,
# oneTBB), no library of synergy's. Installed as synergy::plugin (cmake/SynergyInstall.cmake).
add_library(synergy_plugin INTERFACE)
add_library(synergy::plugin ALIAS synergy_plugin)
set_target_properties(synergy_plugin PROPERTIES EXPORT_NAME plugin)
target_include_directories(synergy_plugin INTERFACE $<BUILD_INTERFACE:${SYNERGY_GENERATED_DIR}>
                                                    $<INSTALL_INTERFACE:${CMAKE_INSTALL_INCLUDEDIR}>)
target_link_libraries(synergy_plugin INTERFACE Eigen3::Eigen TBB::tbb)
target_compile_features(synergy_plugin INTERFACE cxx_std_20)
add_dependencies(synergy_plugin synergy_version_header)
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
