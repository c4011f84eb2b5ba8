# io: file readers and writers (text formats, motion capture, the HDF5 archive). The only layer
# that touches files.
add_library(io
  text_file.cpp
  motion_csv.cpp)
add_library(synergy::io ALIAS io)
target_include_directories(io PUBLIC $<BUILD_INTERFACE:${PROJECT_SOURCE_DIR}>)
target_link_libraries(io PUBLIC core)
synergy_target_warnings(io)
