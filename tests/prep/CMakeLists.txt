# Tests of prep/: retargeting, segmentation and the synthetic reaching generator (real-data tests
# skip without ../shared/mocap).
synergy_add_test(synergy_prep_tests
  LABELS prep
  SOURCES
    retarget_test.cpp
    segmentation_test.cpp
    synthetic_reaching_test.cpp
  LIBS prep)
