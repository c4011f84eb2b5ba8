# core: kinematics, IK optimisers, synergy models, tasks, the controller and the distance. Eigen only.
synergy_library(core
  SOURCES
    errors.cpp
    chain.cpp
    kinematics.cpp
    ik_optimiser.cpp
    synergy_model.cpp
    tabulated_model.cpp
    task.cpp
    options.cpp
    arguments.cpp
    speed_profile.cpp
    motion.cpp
    distance.cpp
    controller.cpp
    batch_scorer.cpp
    batch_kernel_generic.cpp
  PUBLIC_LIBS Eigen3::Eigen)

# The batched kernel (core/batch_kernel.inl), once per instruction set: the build's baseline
# (generic), and on x86-64 AVX2 and AVX-512, chosen at run time (core/batch_scorer.hpp). No FP
# contraction, so lanes compute the same bits on every instruction set; no errno, so √ vectorises.
set(_kernel_flags -ffp-contract=off -fno-math-errno -Wno-psabi)
if(NOT CMAKE_BUILD_TYPE STREQUAL "Debug")
  list(APPEND _kernel_flags -O3)
endif()
set_source_files_properties(batch_kernel_generic.cpp PROPERTIES COMPILE_OPTIONS "${_kernel_flags}")
if(CMAKE_SYSTEM_PROCESSOR MATCHES "x86_64|AMD64|amd64")
  target_sources(core PRIVATE batch_kernel_avx2.cpp batch_kernel_avx512.cpp)
  set_source_files_properties(batch_kernel_avx2.cpp PROPERTIES COMPILE_OPTIONS "${_kernel_flags};-mavx2")
  # GCC 12 reports its own _mm512_undefined_pd (inside _mm512_sqrt_pd) as maybe uninitialised.
  set_source_files_properties(batch_kernel_avx512.cpp PROPERTIES COMPILE_OPTIONS
                              "${_kernel_flags};-mavx512f;-Wno-maybe-uninitialized")
  set_source_files_properties(batch_scorer.cpp PROPERTIES COMPILE_DEFINITIONS SYNERGY_BATCH_X86=1)
endif()
