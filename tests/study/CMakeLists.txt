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
    recovery_test.cpp
  LIBS study nlohmann_json::nlohmann_json)

# The report's statistics recomputed with scipy.stats from the archive's per-run distances read with
# h5py (tests/study/check_report_stats.py): a 576-run synthetic study, about 30 s on 2 cores.
# Skipped (exit 77) without h5py or scipy, a failure under CI.
add_test(NAME study.report_stats_scipy
         COMMAND /usr/bin/python3 ${CMAKE_CURRENT_SOURCE_DIR}/check_report_stats.py --synergy $<TARGET_FILE:synergy>
                 --study ${CMAKE_CURRENT_SOURCE_DIR}/data/stats_check.toml --work ${CMAKE_CURRENT_BINARY_DIR}/report_stats)
set_tests_properties(study.report_stats_scipy PROPERTIES LABELS study TIMEOUT 600 SKIP_RETURN_CODE 77)
