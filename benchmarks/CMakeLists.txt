# synergy_bench: every Google Benchmark of the project in one executable, one source per area.
# Names are stable: figures are compared across versions. Run: build/benchmarks/synergy_bench
add_executable(synergy_bench
  core_bench.cpp
  io_bench.cpp
  search_bench.cpp
  study_bench.cpp)
target_include_directories(synergy_bench PRIVATE ${PROJECT_SOURCE_DIR})
target_link_libraries(synergy_bench PRIVATE core io archive prep search study orocos-kdl benchmark::benchmark benchmark::benchmark_main)
target_compile_definitions(synergy_bench PRIVATE SYNERGY_MOCAP_DIR="${PROJECT_SOURCE_DIR}/../shared/mocap")
synergy_target_warnings(synergy_bench)
add_custom_target(run_bench COMMAND synergy_bench --benchmark_counters_tabular=true DEPENDS synergy_bench
                  COMMENT "Running synergy_bench" USES_TERMINAL)

# synergy_recovery: the recovery benchmark (study/recovery.hpp): known parameters drawn at random,
# fitted by each searcher; docs/results.md "A default searcher that finds known parameters".
add_executable(synergy_recovery recovery.cpp)
target_link_libraries(synergy_recovery PRIVATE study search io core CLI11::CLI11)
target_compile_definitions(synergy_recovery PRIVATE SYNERGY_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
synergy_target_warnings(synergy_recovery)
