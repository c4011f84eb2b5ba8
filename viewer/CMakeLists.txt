# The browser viewer's bundle: viewer/src/*.js with three.js and its OrbitControls (npm, pinned
# by package-lock.json) bundled by esbuild into one script, synergy-viewer.js, that `synergy view`
# inlines in its HTML page (study/view.hpp). The npm packages are installed by
# scripts/setup-viewer.sh (npm ci), never at build time; without them the bundle is not built
# (SYNERGY_VIEWER=AUTO) and `synergy view` says how to get it.
set(SYNERGY_VIEWER_BUILD_DIR ${CMAKE_CURRENT_BINARY_DIR} PARENT_SCOPE)
set(_esbuild ${CMAKE_CURRENT_SOURCE_DIR}/node_modules/.bin/esbuild)
set(_three ${CMAKE_CURRENT_SOURCE_DIR}/node_modules/three)
if(SYNERGY_VIEWER STREQUAL "OFF")
  return()
endif()
if(NOT EXISTS ${_esbuild} OR NOT EXISTS ${_three}/package.json)
  if(SYNERGY_VIEWER STREQUAL "ON")
    message(FATAL_ERROR "SYNERGY_VIEWER=ON but viewer/node_modules is not installed: run scripts/setup-viewer.sh")
  endif()
  message(STATUS "synergy: the viewer bundle is not built (viewer/node_modules missing: scripts/setup-viewer.sh)")
  return()
endif()
file(GLOB _viewer_sources CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/src/*.js)
set(_bundle ${CMAKE_CURRENT_BINARY_DIR}/synergy-viewer.js)
add_custom_command(
  OUTPUT ${_bundle}
  COMMAND ${_esbuild} ${CMAKE_CURRENT_SOURCE_DIR}/src/main.js --bundle --format=iife --minify
          --legal-comments=eof --target=es2020 --log-level=warning --outfile=${_bundle}
  DEPENDS ${_viewer_sources} ${CMAKE_CURRENT_SOURCE_DIR}/package-lock.json
  WORKING_DIRECTORY ${CMAKE_CURRENT_SOURCE_DIR}
  COMMENT "Bundling the viewer (esbuild: three.js + viewer/src)"
  VERBATIM)
add_custom_target(synergy_viewer ALL DEPENDS ${_bundle})
message(STATUS "synergy: the viewer bundle is built with esbuild (synergy view)")
# Installed beside the tool, with the licences of what the bundle contains.
install(FILES ${_bundle} DESTINATION ${SYNERGY_INSTALL_VIEWERDIR})
install(FILES ${_three}/LICENSE DESTINATION ${SYNERGY_INSTALL_VIEWERDIR} RENAME LICENSE.three.txt)
