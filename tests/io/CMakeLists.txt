# Tests of io/ (see tests/CMakeLists.txt for synergy_add_test).

# Read-back of the motion CSV (io/motion_csv.hpp).
synergy_add_test(synergy_motion_csv_tests
  LABELS io
  SOURCES motion_csv_read_test.cpp
  LIBS io)

# Readers and writers (real-data tests skip without ../shared/mocap).
synergy_add_test(synergy_io_tests
  LABELS io
  SOURCES
    bvh_test.cpp
    asf_amc_test.cpp
    arm_extraction_test.cpp
    bvh_writer_test.cpp
    malformed_test.cpp
    hugmp_test.cpp
    board_test.cpp
    sha256_test.cpp
    csv_field_test.cpp
    text_file_test.cpp
    output_path_test.cpp
  LIBS io)
