# io: everything that touches files. Capture readers (BVH, ASF/AMC, HuG-MP, the synthetic set's
# CSV), writers (BVH, motion CSV) and the HDF5 run archive's storage.
synergy_library(io
  SOURCES
    text_file.cpp
    text_scanner.cpp
    skeleton.cpp
    bvh.cpp
    asf_amc.cpp
    arm_extraction.cpp
    bvh_writer.cpp
    bvh_rig.cpp
    load_motion.cpp
    capture_format.cpp
    motion_csv.cpp
    hugmp.cpp
    synthetic_csv.cpp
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
  PUBLIC_LIBS core
  # The archive: HDF5 (C API, private to io).
  PRIVATE_LIBS HDF5::HDF5)
