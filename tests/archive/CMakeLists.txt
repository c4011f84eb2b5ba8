# Tests of archive/ (see tests/CMakeLists.txt for synergy_add_test).

# The HDF5 archive: layer, records, writer, merge, and kills of a writing child process.
synergy_add_test(synergy_archive_tests
  LABELS archive
  SOURCES archive_test.cpp archive_kill_test.cpp integrity_test.cpp
  # Raw HDF5 too: tests edit archives behind the archive layer's back to check that it refuses them.
  LIBS archive HDF5::HDF5)
