# Tests of the study runner (apps/sweep.*, apps/generalise.*, apps/report.*).
synergy_add_test(synergy_study_tests
  LABELS study
  SOURCES sweep_test.cpp generalise_test.cpp
  LIBS study)
