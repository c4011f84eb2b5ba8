# GoogleTest suites, one executable per library, mirroring the sources (tests/core/chain_test.cpp
# tests core/chain.*). Tests that read ../shared/mocap skip cleanly when it is absent.
include(GoogleTest)

# Location of the shared real captures; tests skip when it does not exist.
set(SYNERGY_MOCAP_DIR "${PROJECT_SOURCE_DIR}/../shared/mocap" CACHE PATH "Real motion captures for tests")

# synergy_add_test(name LABELS l1 [l2…] SOURCES s1 … LIBS l1 …)
function(synergy_add_test name)
  cmake_parse_arguments(T "" "" "LABELS;SOURCES;LIBS" ${ARGN})
  add_executable(${name} ${T_SOURCES})
  target_include_directories(${name} PRIVATE ${PROJECT_SOURCE_DIR} ${PROJECT_SOURCE_DIR}/tests ${CMAKE_CURRENT_SOURCE_DIR})
  target_link_libraries(${name} PRIVATE ${T_LIBS} GTest::gtest GTest::gtest_main)
  target_compile_definitions(${name} PRIVATE SYNERGY_MOCAP_DIR="${SYNERGY_MOCAP_DIR}"
                                             SYNERGY_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
  synergy_target_warnings(${name})
  # Escape the list so several labels survive gtest_discover_tests' argument parsing.
  string(REPLACE ";" "\\;" labels "${T_LABELS}")
  gtest_discover_tests(${name} PROPERTIES LABELS "${labels}" DISCOVERY_TIMEOUT 60)
endfunction()

add_subdirectory(core)
add_subdirectory(io)
add_subdirectory(archive)
add_subdirectory(prep)
add_subdirectory(search)
add_subdirectory(study)
add_subdirectory(cli)
if(SYNERGY_BUILD_PYTHON)
  add_subdirectory(python)
endif()
# Distributed sweeps against single-process ones (scripts/check_mpi.sh, docs/cluster.md): about
# 40 s on 2 cores; the HuG-MP part needs ../shared/mocap (skipped without it, a failure under CI).
if(SYNERGY_HAVE_MPI)
  add_test(NAME mpi.check_mpi COMMAND ${PROJECT_SOURCE_DIR}/scripts/check_mpi.sh --hugmp ${CMAKE_BINARY_DIR})
  set_tests_properties(mpi.check_mpi PROPERTIES LABELS mpi TIMEOUT 900 PROCESSORS 2
                       ENVIRONMENT "SYNERGY_MOCAP_DIR=${SYNERGY_MOCAP_DIR}")
endif()
# The viewer page in headless Chromium (scripts/check_viewer.sh, viewer/test/page_test.mjs): about
# 10 s; skipped (exit 77) without Chromium, Node.js, viewer/node_modules or ../shared/mocap, a
# failure under CI.
add_test(NAME viewer.check_viewer COMMAND ${PROJECT_SOURCE_DIR}/scripts/check_viewer.sh ${CMAKE_BINARY_DIR}
                                          ${CMAKE_BINARY_DIR}/tests/viewer_out)
set_tests_properties(viewer.check_viewer PROPERTIES LABELS viewer TIMEOUT 300 SKIP_RETURN_CODE 77
                     ENVIRONMENT "SYNERGY_MOCAP_DIR=${SYNERGY_MOCAP_DIR}")
# A sweep and a merge on a 2 MiB tmpfs that fills up (scripts/check_disk_full.sh): about 8 s;
# needs mount (root or passwordless sudo): skipped (exit 77) without it, a failure under CI.
add_test(NAME archive.check_disk_full COMMAND ${PROJECT_SOURCE_DIR}/scripts/check_disk_full.sh ${CMAKE_BINARY_DIR})
set_tests_properties(archive.check_disk_full PROPERTIES LABELS archive TIMEOUT 300 SKIP_RETURN_CODE 77 RUN_SERIAL TRUE)
# 60 bit-flipped run files and archives, each read by archive list, replay and merge
# (scripts/mutate_archives.py): zero signals, zero hangs, one-line refusals. Each kind runs under
# the trust that promises it: stale files (their record no longer matches) and records of format 1
# under the default; resealed files (a forged record, which makes a file "verified" and read in
# the process, docs/archive.md "Trust") under SYNERGY_UNTRUSTED=1, where libhdf5's own faults on
# them are contained in the child parse. About 15 s (45 s under ASan). The full 2,000-case run is
# a documented command (docs/archive.md).
add_test(NAME archive.mutate_archives
         COMMAND /usr/bin/python3 ${PROJECT_SOURCE_DIR}/scripts/mutate_archives.py --synergy $<TARGET_FILE:synergy>
                 --make-archive ${PROJECT_SOURCE_DIR}/datasets/studies/synthetic_quick.toml --count 40 --seed 1
                 --kinds stale,legacy --work ${CMAKE_BINARY_DIR}/tests/mutate_archives --timeout 60)
set_tests_properties(archive.mutate_archives PROPERTIES LABELS archive TIMEOUT 600)
add_test(NAME archive.mutate_archives_untrusted
         COMMAND /usr/bin/python3 ${PROJECT_SOURCE_DIR}/scripts/mutate_archives.py --synergy $<TARGET_FILE:synergy>
                 --make-archive ${PROJECT_SOURCE_DIR}/datasets/studies/synthetic_quick.toml --count 20 --seed 1
                 --kinds resealed --untrusted --work ${CMAKE_BINARY_DIR}/tests/mutate_archives_untrusted
                 --timeout 60)
set_tests_properties(archive.mutate_archives_untrusted PROPERTIES LABELS archive TIMEOUT 600)
