# Records the git commit and dirty flag of the source tree in a generated header, so archives
# can state exactly which code produced them. Re-run at every build through a custom target.
set(SYNERGY_GENERATED_DIR ${CMAKE_BINARY_DIR}/generated)
file(MAKE_DIRECTORY ${SYNERGY_GENERATED_DIR}/synergy)
add_custom_target(synergy_version_header
  COMMAND ${CMAKE_COMMAND} -DSRC=${CMAKE_SOURCE_DIR}
          -DOUT=${SYNERGY_GENERATED_DIR}/synergy/build_info.hpp
          -DVERSION=${PROJECT_VERSION}
          -P ${CMAKE_SOURCE_DIR}/cmake/WriteBuildInfo.cmake
  BYPRODUCTS ${SYNERGY_GENERATED_DIR}/synergy/build_info.hpp
  COMMENT "Recording git commit for provenance")
