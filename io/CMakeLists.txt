# io: captures and motion files. Readers (BVH, ASF/AMC, HuG-MP, the synthetic set's CSV, synergy's
# motion CSV), writers (BVH, motion CSV) and the text-file helpers every reader shares (IoError);
# the run archive is its own layer, archive/.
synergy_library(io
  SOURCES
    text_file.cpp
    sha256.cpp
    csv_field.cpp
    output_path.cpp
    text_scanner.cpp
    skeleton.cpp
    bvh.cpp
    asf_amc.cpp
    arm_extraction.cpp
    bvh_writer.cpp
    bvh_rig.cpp
    load_motion.cpp
    capture_format.cpp
    empty_selection.cpp
    motion_csv.cpp
    hugmp.cpp
    synthetic_csv.cpp
  PUBLIC_LIBS core)
