# archive: the HDF5 run archive. What a run stores (run_record), the files' integrity record, the
# HDF5 layer, per-run crash-safe commits in ARCHIVE.runs/, the merge, the lock, the reader and the
# single writer. Above io (whose text_file.hpp gives IoError and its file:line messages); HDF5 is
# private to it.
synergy_library(archive
  SOURCES
    integrity.cpp
    hdf5.cpp
    run_record.cpp
    archive_provenance.cpp
    archive_layout.cpp
    archive_commit.cpp
    archive_merge.cpp
    archive_reader.cpp
    archive_writer.cpp
    archive_lock.cpp
  PUBLIC_LIBS core io
  PRIVATE_LIBS HDF5::HDF5)
