# A project of its own that uses an installed synergy (examples/README.md):
#   cmake -S examples/downstream -B build-downstream -DCMAKE_PREFIX_PATH=PREFIX
#   cmake --build build-downstream
#   build-downstream/downstream_sweep datasets/synthetic_reaching/reaching.csv out/downstream.h5
#   synergy --plugin build-downstream/libdownstream_plugin.so replay out/downstream.h5 RUN
cmake_minimum_required(VERSION 3.22)
# C as well: synergy's archive links HDF5, which CMake finds with the C compiler.
project(synergy_downstream LANGUAGES C CXX)

set(CMAKE_CXX_STANDARD 20)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
if(NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
  set(CMAKE_BUILD_TYPE Release CACHE STRING "Build type" FORCE)
endif()

# 0.1: the same minor release (synergyConfigVersion.cmake accepts 0.1.x only).
find_package(synergy 0.1 REQUIRED)

set(_warnings -Wall -Wextra -Wpedantic -Wshadow -Wconversion -Wno-sign-conversion)
add_executable(downstream_sweep main.cpp downstream_models.cpp)
# synergy::study brings the layers below it (core, io, archive, prep, search) and their packages.
target_link_libraries(downstream_sweep PRIVATE synergy::study)
target_compile_options(downstream_sweep PRIVATE ${_warnings})

# The same model and searcher as a plug-in of the installed `synergy` (docs/extending.md,
# "Plug-ins"): a MODULE library on synergy::plugin (headers only: the tool provides the code).
add_library(downstream_plugin MODULE plugin.cpp downstream_models.cpp)
target_link_libraries(downstream_plugin PRIVATE synergy::plugin)
target_compile_options(downstream_plugin PRIVATE ${_warnings})
