# Install rules and the CMake package: `cmake --install BUILD --prefix P` gives
#   P/lib/libsynergy_{core,io,prep,search,study}.a, P/include/synergy/<layer>/*.hpp and
#   P/include/synergy/build_info.hpp, P/lib/cmake/synergy/ (find_package(synergy): the imported
#   targets synergy::core … synergy::study), P/bin/synergy, P/share/synergy/scripts/plot_results.py
#   and P/share/doc/synergy/ (README, LICENSE, docs/).
# scripts/check_install.sh installs a build and builds examples/downstream against it.
include(CMakePackageConfigHelpers)

set(SYNERGY_INSTALL_CMAKEDIR ${CMAKE_INSTALL_LIBDIR}/cmake/synergy)
set(_layers core io prep search study)

install(TARGETS ${_layers} EXPORT synergyTargets
  ARCHIVE DESTINATION ${CMAKE_INSTALL_LIBDIR}
  LIBRARY DESTINATION ${CMAKE_INSTALL_LIBDIR})
# The sources are flat (core/chain.hpp) and included as <synergy/core/chain.hpp> through the build
# tree's links (cmake/SynergyIncludeTree.cmake); installed, the headers are that tree for real.
foreach(layer ${_layers})
  install(DIRECTORY ${PROJECT_SOURCE_DIR}/${layer}/ DESTINATION ${CMAKE_INSTALL_INCLUDEDIR}/synergy/${layer}
          FILES_MATCHING PATTERN "*.hpp")
endforeach()
install(FILES ${SYNERGY_GENERATED_DIR}/synergy/build_info.hpp DESTINATION ${CMAKE_INSTALL_INCLUDEDIR}/synergy)

install(EXPORT synergyTargets NAMESPACE synergy:: DESTINATION ${SYNERGY_INSTALL_CMAKEDIR})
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
