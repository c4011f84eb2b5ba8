# Install rules and the CMake package: `cmake --install BUILD --prefix P` gives
#   P/lib/libsynergy_{core,io,archive,prep,search,study}.a, the public headers
#   P/include/synergy/<layer>/*.hpp and P/include/synergy/build_info.hpp, P/lib/cmake/synergy/
#   (find_package(synergy [COMPONENTS …]): the imported targets synergy::core … synergy::study and
#   synergy::plugin, one export file per layer), P/bin/synergy, P/share/synergy/scripts/plot_results.py
#   and P/share/doc/synergy/ (README, LICENSE, docs/).
# Public headers: every <layer>/*.hpp except the internal ones listed in cmake/internal_headers.txt,
# which are not installed (docs/extending.md, "Public and internal headers"). An explicit list of
# internals rather than of public headers, so a new public header (study/runner.hpp, included by
# study/sweep.hpp) is installed without touching this file; the price is that a new internal
# header must be listed. What is public is the include closure of what a user needs to write and
# register a model, an IK optimiser and a searcher, run a study or a fit, load motions, read an
# archive and replay a run.
# scripts/check_install.sh installs a build, checks that the installed headers include only
# installed headers and that no internal one is there, and builds examples/downstream against it.
include(CMakePackageConfigHelpers)

set(SYNERGY_INSTALL_CMAKEDIR ${CMAKE_INSTALL_LIBDIR}/cmake/synergy)
set(_layers core io archive prep search study)

# One export file per layer (synergy_<layer>Targets.cmake), so that synergyConfig.cmake loads, and
# finds the packages of, only the layers a project asks for (its components) and those below them:
# a C++-only project on synergy::core needs Eigen, not HDF5 and the C compiler. synergy::plugin,
# what a plug-in of the tool compiles against (apps/CMakeLists.txt), is a component too.
foreach(layer ${_layers})
  install(TARGETS ${layer} EXPORT synergy_${layer}Targets
    ARCHIVE DESTINATION ${CMAKE_INSTALL_LIBDIR}
    LIBRARY DESTINATION ${CMAKE_INSTALL_LIBDIR})
  install(EXPORT synergy_${layer}Targets NAMESPACE synergy:: DESTINATION ${SYNERGY_INSTALL_CMAKEDIR})
endforeach()
install(TARGETS synergy_plugin EXPORT synergy_pluginTargets)
install(EXPORT synergy_pluginTargets NAMESPACE synergy:: DESTINATION ${SYNERGY_INSTALL_CMAKEDIR})
# The sources are flat (core/chain.hpp) and included as <synergy/core/chain.hpp> through the build
# tree's links (cmake/SynergyIncludeTree.cmake), internal headers included; installed, the public
# headers are that tree for real. The layer folders are globbed at install time, so a header added
# since configuring is installed too.
set(_internal_list ${CMAKE_CURRENT_LIST_DIR}/internal_headers.txt)
set_property(DIRECTORY ${PROJECT_SOURCE_DIR} APPEND PROPERTY CMAKE_CONFIGURE_DEPENDS ${_internal_list})
file(STRINGS ${_internal_list} _internal_lines REGEX "^[^# \t]")
set(_internal_headers)
foreach(line ${_internal_lines})
  string(REGEX REPLACE "[ \t].*" "" header "${line}")
  if(NOT header MATCHES "^([a-z]+)/[A-Za-z0-9_]+\\.hpp$" OR NOT CMAKE_MATCH_1 IN_LIST _layers)
    message(FATAL_ERROR "${_internal_list}: '${header}' is not LAYER/NAME.hpp of a layer (${_layers})")
  endif()
  if(NOT EXISTS ${PROJECT_SOURCE_DIR}/${header})
    message(FATAL_ERROR "${_internal_list}: ${header} does not exist (renamed or removed? update the list)")
  endif()
  list(APPEND _internal_headers ${header})
endforeach()
foreach(layer ${_layers})
  set(_exclude)
  foreach(header ${_internal_headers})
    if(header MATCHES "^${layer}/(.*)$")
      list(APPEND _exclude PATTERN ${CMAKE_MATCH_1} EXCLUDE)
    endif()
  endforeach()
  install(DIRECTORY ${PROJECT_SOURCE_DIR}/${layer}/ DESTINATION ${CMAKE_INSTALL_INCLUDEDIR}/synergy/${layer}
          FILES_MATCHING PATTERN "*.hpp" ${_exclude})
endforeach()
install(FILES ${SYNERGY_GENERATED_DIR}/synergy/build_info.hpp DESTINATION ${CMAKE_INSTALL_INCLUDEDIR}/synergy)

configure_package_config_file(${CMAKE_CURRENT_LIST_DIR}/synergyConfig.cmake.in
  ${CMAKE_CURRENT_BINARY_DIR}/synergyConfig.cmake INSTALL_DESTINATION ${SYNERGY_INSTALL_CMAKEDIR})
# Before 1.0 a minor release may change the API (headers, options, archive fields), so only the
# same 0.MINOR is compatible: find_package(synergy 0.1) accepts 0.1.x, not 0.2. SameMajorVersion
# would promise 0.1 code builds against 0.9.
write_basic_package_version_file(${CMAKE_CURRENT_BINARY_DIR}/synergyConfigVersion.cmake
  VERSION ${PROJECT_VERSION} COMPATIBILITY SameMinorVersion)
install(FILES ${CMAKE_CURRENT_BINARY_DIR}/synergyConfig.cmake ${CMAKE_CURRENT_BINARY_DIR}/synergyConfigVersion.cmake
        DESTINATION ${SYNERGY_INSTALL_CMAKEDIR})

# The command-line tool and the figure script it runs for `report --plots` (apps/cmd_report.cpp
# finds it at SYNERGY_INSTALL_SCRIPTSDIR relative to the executable).
install(TARGETS synergy RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})
install(PROGRAMS ${PROJECT_SOURCE_DIR}/scripts/plot_results.py DESTINATION ${SYNERGY_INSTALL_SCRIPTSDIR})

install(FILES ${PROJECT_SOURCE_DIR}/README.md ${PROJECT_SOURCE_DIR}/LICENSE DESTINATION ${CMAKE_INSTALL_DOCDIR})
# The whole docs folder, so results.md's figures/*.png and archive.md's archive_replay.py resolve.
install(DIRECTORY ${PROJECT_SOURCE_DIR}/docs/ DESTINATION ${CMAKE_INSTALL_DOCDIR}/docs)
