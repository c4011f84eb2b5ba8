// One entry point that loads any supported motion file as arm Motions in the trunk frame, chosen
// by file extension: .bvh (BVH), .amc (Acclaim, with its ASF given or found beside it). The CLI's
// inspect and convert go through here, so a new format is one branch in load_any_motion (see the
// "Extension point" comments in load_motion.cpp) plus, if it needs any, a field in LoadOptions.
#pragma once

#include <optional>
#include <string>
#include <vector>

#include <synergy/core/motion.hpp>
#include <synergy/io/arm_extraction.hpp>
#include <synergy/io/asf_amc.hpp>
#include <synergy/io/bvh.hpp>
#include <synergy/io/hugmp.hpp>
#include <synergy/io/motion_csv.hpp>
#include <synergy/io/synthetic_csv.hpp>

namespace synergy::io {

struct LoadOptions {
  ArmOptions arm;
  BvhOptions bvh;
  AsfOptions asf;
  AmcOptions amc;
  /// ASF skeleton of an AMC file; empty = find_skeleton_for_amc.
  std::string skeleton;
  // Extension point: options of further formats go below.
  HugmpOptions hugmp;  ///< HuG-MP joint-angle CSV (io/hugmp.hpp): arm lengths, motions table
};

/// Lower-case extension with its dot (".bvh"), or empty.
std::string file_extension(const std::string& path);

/// The ASF of an AMC file when it is unambiguous: in the AMC's folder or in ../asf/, the file
/// HDM_<actor>.asf for an AMC named HDM_<actor>_…, else the only .asf there. Throws IoError
/// (asking for --skeleton) when none or several candidates exist.
std::string find_skeleton_for_amc(const std::string& amc_path);

/// A skeleton-based capture (BVH, or AMC with its ASF) and the arm found in it.
struct LoadedCapture {
  std::string format;         ///< "BVH" or "ASF/AMC"
  std::string skeleton_path;  ///< the ASF for AMC; the file itself for BVH
  Capture capture;
  ArmMapping arm;
};

/// Loads a .bvh or .amc file with its skeleton and finds the arm; nullopt for a file type that is
/// not skeleton-based. Throws IoError for unreadable or malformed input.
std::optional<LoadedCapture> load_capture(const std::string& path, const LoadOptions& options = {});

/// The format of a motion file, from its extension and, for .csv, its first line: "bvh", "amc",
/// "hugmp" (HuG-MP joint angles), "synthetic" (the bundled synthetic set) or "csv" (synergy's own
/// motion CSV, io/motion_csv.hpp). Throws IoError naming the file when it is missing or none fits.
/// The one dispatch of formats: a new format is a reader plus a branch here and in load_any_motion.
std::string motion_file_format(const std::string& path);

/// The format names motion_file_format returns (and study files accept as a source's format).
std::vector<std::string> motion_formats();

/// Every arm motion the file holds (one for BVH and AMC; many for a dataset file). Throws IoError
/// naming the file for an unknown type or malformed content.
std::vector<Motion> load_any_motion(const std::string& path, const LoadOptions& options = {});

}  // namespace synergy::io
