# search: the fitting objective, searchers (the paper's meta-heuristic, pagmo2's) and the oneTBB engine.
synergy_library(search
  SOURCES
    objective.cpp
    engine.cpp
    annealer.cpp
    adaptive_annealer.cpp
    pagmo_searchers.cpp
    searcher.cpp
  PUBLIC_LIBS core TBB::tbb
  PRIVATE_LIBS Pagmo::pagmo)
