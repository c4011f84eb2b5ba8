# Tests of search/ (see tests/CMakeLists.txt for synergy_add_test).

# Objective, the paper's meta-heuristic, pagmo searchers, the engine and parameter recovery.
synergy_add_test(synergy_search_tests
  LABELS search
  SOURCES random_test.cpp objective_test.cpp annealer_test.cpp searcher_test.cpp engine_test.cpp recovery_test.cpp
          batched_search_test.cpp adaptive_annealer_test.cpp
  LIBS search)
