cmake_minimum_required(VERSION 3.22)
project(synergy VERSION 0.1.0 DESCRIPTION "Learning and synthesising arm joint synergies" LANGUAGES C CXX)

set(CMAKE_CXX_STANDARD 20)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
set(CMAKE_EXPORT_COMPILE_COMMANDS ON)
if(NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
  set(CMAKE_BUILD_TYPE Release CACHE STRING "Build type" FORCE)
endif()

option(SYNERGY_WERROR "Treat compiler warnings as errors (on in CI)" OFF)
option(SYNERGY_BUILD_TESTS "Build the GoogleTest suite" ON)
option(SYNERGY_BUILD_BENCHMARKS "Build the Google Benchmark executable synergy_bench" ON)
set(SYNERGY_SANITIZE "" CACHE STRING "Sanitizers to build with: empty, 'address;undefined' or 'thread'")
option(SYNERGY_BUILD_PYTHON "Build the Python package (python/, pybind11; docs/python.md)" ON)
set(SYNERGY_MPI "AUTO" CACHE STRING "Distributed sweeps over MPI (cluster/, docs/cluster.md): AUTO (when found), ON or OFF")
set_property(CACHE SYNERGY_MPI PROPERTY STRINGS AUTO ON OFF)
set(SYNERGY_VIEWER "AUTO" CACHE STRING "The browser viewer's bundle (viewer/, Node.js + esbuild; synergy view): AUTO (when viewer/node_modules is installed), ON or OFF")
set_property(CACHE SYNERGY_VIEWER PROPERTY STRINGS AUTO ON OFF)
option(SYNERGY_FUZZ "Build the libFuzzer harnesses in fuzz/ (clang only; see scripts/fuzz.sh)" OFF)

# The Python module links the static libraries into a shared object: they must be PIC.
if(SYNERGY_BUILD_PYTHON)
  set(CMAKE_POSITION_INDEPENDENT_CODE ON)
endif()

list(APPEND CMAKE_MODULE_PATH ${CMAKE_CURRENT_SOURCE_DIR}/cmake)
# ccache, when installed, for every configuration (Release, sanitizers, fuzzers): a machine that
# built the tree before rebuilds only what changed, whatever folder the clone is in.
include(SynergyCcache)
include(SynergyWarnings)
# Install layout (bin, lib, include, share, share/doc/synergy); the rules are in SynergyInstall.
include(GNUInstallDirs)
set(SYNERGY_INSTALL_SCRIPTSDIR ${CMAKE_INSTALL_DATADIR}/synergy/scripts)
set(SYNERGY_INSTALL_FULL_SCRIPTSDIR ${CMAKE_INSTALL_FULL_DATADIR}/synergy/scripts)
set(SYNERGY_INSTALL_VIEWERDIR ${CMAKE_INSTALL_DATADIR}/synergy/viewer)
set(SYNERGY_INSTALL_FULL_VIEWERDIR ${CMAKE_INSTALL_FULL_DATADIR}/synergy/viewer)

# Third-party packages, all from Debian (see scripts/setup-debian.sh).
find_package(Eigen3 3.4 REQUIRED NO_MODULE)
find_package(TBB REQUIRED)
find_package(HDF5 REQUIRED COMPONENTS C)
find_package(CLI11 REQUIRED)
find_package(tomlplusplus REQUIRED)
find_package(nlohmann_json 3 REQUIRED)
find_package(pagmo REQUIRED)
set(SYNERGY_HAVE_MPI OFF)
if(NOT SYNERGY_MPI STREQUAL "OFF")
  if(SYNERGY_MPI STREQUAL "ON")
    find_package(MPI REQUIRED COMPONENTS C)
  else()
    find_package(MPI QUIET COMPONENTS C)
  endif()
  if(MPI_C_FOUND)
    set(SYNERGY_HAVE_MPI ON)
    message(STATUS "synergy: distributed sweeps over MPI (MPI ${MPI_C_VERSION})")
  else()
    message(STATUS "synergy: no MPI found: synergy sweep --mpi disabled (Debian: libopenmpi-dev openmpi-bin)")
  endif()
endif()

if(SYNERGY_SANITIZE)
  string(REPLACE ";" "," _san "${SYNERGY_SANITIZE}")
  add_compile_options(-fsanitize=${_san} -fno-omit-frame-pointer -fno-sanitize-recover=all)
  # The sanitizers' instrumentation makes GCC 12 report -Wmaybe-uninitialized inside libstdc++
  # (std::regex, std::function) that the normal build does not: keep them warnings there.
  if(CMAKE_CXX_COMPILER_ID STREQUAL "GNU")
    add_compile_options(-Wno-error=maybe-uninitialized)
  endif()
  # Under ASan Eigen stops trusting malloc's alignment and switches to its own aligned allocator,
  # which breaks objects shared with uninstrumented libraries built with Eigen (pagmo2's CMA-ES
  # frees in our code what libpagmo allocated). ASan's malloc is 16-byte aligned on x86-64, as
  # glibc's is, so keep Eigen's normal allocator.
  add_compile_definitions(EIGEN_MALLOC_ALREADY_ALIGNED=1)
  add_link_options(-fsanitize=${_san})
endif()

if(SYNERGY_FUZZ)
  if(NOT CMAKE_CXX_COMPILER_ID MATCHES "Clang")
    message(FATAL_ERROR "SYNERGY_FUZZ needs clang (CXX=clang++), not ${CMAKE_CXX_COMPILER_ID}")
  endif()
  add_compile_options(-fsanitize=fuzzer-no-link,address -fno-omit-frame-pointer -g)
  add_link_options(-fsanitize=address)
endif()

# Git provenance for archives: commit and dirty flag at configure time.
include(SynergyVersion)
# Headers are included as <synergy/LAYER/NAME.hpp>, the form an installed package has.
include(SynergyIncludeTree)

# The layers, bottom up: core (Eigen) -> io (captures) -> archive (HDF5 runs), prep (data
# preparation), search (oneTBB)
# -> study (sweeps, reports) -> apps (the command-line tool).
add_subdirectory(core)
add_subdirectory(io)
add_subdirectory(archive)
add_subdirectory(prep)
add_subdirectory(search)
add_subdirectory(study)
add_subdirectory(cluster)
# The browser viewer's JavaScript (three.js + viewer/src, bundled by esbuild) for synergy view.
add_subdirectory(viewer)
add_subdirectory(apps)
if(SYNERGY_BUILD_PYTHON)
  add_subdirectory(python)
endif()
if(SYNERGY_FUZZ)
  add_subdirectory(fuzz)
endif()
# cmake --install: the libraries as the CMake package synergy (find_package(synergy)), their
# headers, the command-line tool, the figure script and the docs.
include(SynergyInstall)

if(SYNERGY_BUILD_TESTS)
  enable_testing()
  find_package(GTest REQUIRED)
  find_package(orocos_kdl REQUIRED)
  add_subdirectory(tests)
endif()

if(SYNERGY_BUILD_BENCHMARKS)
  find_package(benchmark REQUIRED)
  find_package(orocos_kdl REQUIRED)
  add_subdirectory(benchmarks)
endif()
