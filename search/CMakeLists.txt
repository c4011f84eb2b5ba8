# search: the fitting objective, searchers and the oneTBB engine.
add_library(search INTERFACE)
add_library(synergy::search ALIAS search)
target_link_libraries(search INTERFACE core TBB::tbb)
