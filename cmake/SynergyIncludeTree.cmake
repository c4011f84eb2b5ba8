# The build tree's include folder: ${SYNERGY_GENERATED_DIR}/synergy/<layer> links to the source
# folder <layer>, so every header is included as <synergy/core/chain.hpp>, as it will be from an
# installed package, while the sources stay flat (core/chain.hpp). build_info.hpp is generated
# into the same folder (cmake/SynergyVersion.cmake).
foreach(layer core io archive prep search study cluster)
  set(link ${SYNERGY_GENERATED_DIR}/synergy/${layer})
  if(NOT EXISTS ${link})
    file(CREATE_LINK ${PROJECT_SOURCE_DIR}/${layer} ${link} SYMBOLIC)
  endif()
endforeach()

# synergy_library(name SOURCES ... PUBLIC_LIBS ... PRIVATE_LIBS ...): one layer's library, with the
# include tree and the project's warnings. Installed, it is synergy::<name> of the package
# (cmake/SynergyInstall.cmake), as libsynergy_<name>.a: a bare libcore.a would clash in a prefix.
function(synergy_library name)
  cmake_parse_arguments(L "" "" "SOURCES;PUBLIC_LIBS;PRIVATE_LIBS" ${ARGN})
  add_library(${name} ${L_SOURCES})
  add_library(synergy::${name} ALIAS ${name})
  set_target_properties(${name} PROPERTIES EXPORT_NAME ${name} OUTPUT_NAME synergy_${name})
  target_include_directories(${name} PUBLIC $<BUILD_INTERFACE:${SYNERGY_GENERATED_DIR}>
                                            $<INSTALL_INTERFACE:${CMAKE_INSTALL_INCLUDEDIR}>)
  target_link_libraries(${name} PUBLIC ${L_PUBLIC_LIBS} PRIVATE ${L_PRIVATE_LIBS})
  add_dependencies(${name} synergy_version_header)
  synergy_target_warnings(${name})
endfunction()
