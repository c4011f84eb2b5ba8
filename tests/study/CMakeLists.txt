# Tests of study/: study files and their resolution into training groups, the sweep runner,
# generalisation, reports and replay; the BVH rig export of real runs (bvh_rig_test.cpp); the viewer page (view_test.cpp).
synergy_add_test(synergy_study_tests
  LABELS study
  SOURCES
    config_test.cpp
    sweep_test.cpp
    fingerprint_test.cpp
    generalise_test.cpp
    replay_test.cpp
    extension_test.cpp
    fit_stop_test.cpp
    schedule_test.cpp
    runner_test.cpp
    bvh_rig_test.cpp
    view_test.cpp
    batch_real_test.cpp
    nesting_test.cpp
    registered_names_test.cpp
    stats_test.cpp
    data_root_test.cpp
    bounds_test.cpp
    fit_progress_test.cpp
  LIBS study nlohmann_json::nlohmann_json)
