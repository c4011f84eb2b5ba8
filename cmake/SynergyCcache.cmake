# Compiles through ccache when it is installed (scripts/setup-debian.sh installs it), unless the
# user chose a launcher or turned it off with -DSYNERGY_CCACHE=OFF.
#
# base_dir is the source root, so a fresh clone in another folder hits the cache of an earlier
# one; hash_dir off, so the build folder's path (in -g debug info) does not split the cache.
# The cache itself is ccache's default (~/.cache/ccache), shared by every clone on the machine.
option(SYNERGY_CCACHE "Compile through ccache when it is installed" ON)
if(SYNERGY_CCACHE AND NOT CMAKE_CXX_COMPILER_LAUNCHER)
  find_program(SYNERGY_CCACHE_PROGRAM ccache)
  if(SYNERGY_CCACHE_PROGRAM)
    set(_launcher ${CMAKE_COMMAND} -E env CCACHE_BASEDIR=${CMAKE_SOURCE_DIR} CCACHE_NOHASHDIR=1
        ${SYNERGY_CCACHE_PROGRAM})
    set(CMAKE_C_COMPILER_LAUNCHER ${_launcher})
    set(CMAKE_CXX_COMPILER_LAUNCHER ${_launcher})
    message(STATUS "synergy: compiling through ccache (${SYNERGY_CCACHE_PROGRAM})")
  endif()
endif()
