# Tests of core/: kinematics against finite differences and Orocos KDL, optimisers against
# JacobiSVD, hand-computed models and distances, the controller's time and stop rules.
synergy_add_test(synergy_core_tests
  LABELS core
  SOURCES
    chain_test.cpp
    kinematics_test.cpp
    ik_optimiser_test.cpp
    synergy_model_test.cpp
    controller_test.cpp
    distance_test.cpp
    speed_profile_test.cpp
    tabulated_model_test.cpp
    batch_scorer_test.cpp
    arguments_test.cpp
  LIBS core orocos-kdl)

# Every project exception's kind and exit code (core/errors.hpp); a binary of its own because the
# exceptions of io, archive and search are checked too.
synergy_add_test(synergy_errors_tests
  LABELS core
  SOURCES errors_test.cpp
  LIBS core io archive search)

# A separate binary: it replaces the global operator new to count allocations.
synergy_add_test(synergy_alloc_tests
  LABELS core
  SOURCES allocation_test.cpp
  LIBS core)
