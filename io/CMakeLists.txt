# io: file readers and writers (text formats, motion capture, the HDF5 archive). The only layer
# that touches files.
add_library(io
  text_file.cpp
  text_scanner.cpp
  skeleton.cpp
  bvh.cpp
  asf_amc.cpp
  arm_extraction.cpp
  bvh_writer.cpp
  load_motion.cpp
  motion_csv.cpp
  hugmp.cpp
  task_extraction.cpp
  retarget.cpp
  synthetic_reaching.cpp
  hdf5.cpp
  run_record.cpp
  archive.cpp
  replay.cpp
  study.cpp)
add_library(synergy::io ALIAS io)
target_include_directories(io PUBLIC $<BUILD_INTERFACE:${PROJECT_SOURCE_DIR}>)
target_link_libraries(io PUBLIC core)
# The archive: HDF5 (C API, private to io) and the generated build_info.hpp for provenance.
target_link_libraries(io PRIVATE HDF5::HDF5)
# Study files are TOML (toml++).
target_link_libraries(io PRIVATE tomlplusplus::tomlplusplus)
target_include_directories(io PRIVATE ${SYNERGY_GENERATED_DIR})
add_dependencies(io synergy_version_header)
synergy_target_warnings(io)
