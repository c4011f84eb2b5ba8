# search: the fitting objective, searchers (the paper's meta-heuristic, pagmo2's) and the oneTBB engine.
add_library(search
  objective.cpp
  engine.cpp
  annealer.cpp
  pagmo_searchers.cpp
  searcher.cpp)
add_library(synergy::search ALIAS search)
target_include_directories(search PUBLIC $<BUILD_INTERFACE:${PROJECT_SOURCE_DIR}>)
target_link_libraries(search PUBLIC core TBB::tbb PRIVATE Pagmo::pagmo)
synergy_target_warnings(search)
