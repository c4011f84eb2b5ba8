// One entry point that loads any motion file as arm Motions in the trunk frame, in whichever
// registered capture format (io/capture_format.hpp) recognises it: by its extension and, where
// several formats share one (.csv), its first lines. The CLI's inspect, convert and fit go through
// here, and study sources through the same registrations, so a new format is its reader plus one
// register_capture_format call (docs/extending.md).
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
  HugmpOptions hugmp;
  /// Values of the options the file's format describes (CaptureFormat::options): a study source's
  /// `options` table, `--format-option KEY=VALUE`. A key the format does not describe is an
  /// InputError when the file is read.
  OptionValues format_options;  ///< HuG-MP joint-angle CSV (io/hugmp.hpp): arm lengths, motions table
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

/// Loads a skeleton-based file (.bvh, .amc: a format with CaptureFormat::capture) with its skeleton
/// and finds the arm; nullopt for a file type that is not skeleton-based. Throws IoError for
/// unreadable or malformed input.
std::optional<LoadedCapture> load_capture(const std::string& path, const LoadOptions& options = {});

/// The registered format of a motion file, from its extension and, where several formats share
/// it, their sniffs of its first 4096 characters: "bvh", "amc", "hugmp" (HuG-MP joint angles),
/// "synthetic" (the bundled synthetic set), "csv" (synergy's own motion CSV, io/motion_csv.hpp) or
/// a user's. Throws IoError naming the file when it is missing or no format fits.
std::string motion_file_format(const std::string& path);

/// The registered format names (capture_format_names(): what study files accept as a format).
std::vector<std::string> motion_formats();

/// Every arm motion the file holds (one for BVH and AMC; many for a dataset file), read by its
/// format's CaptureFormat::read. Throws IoError naming the file for an unknown type or malformed
/// content.
std::vector<Motion> load_any_motion(const std::string& path, const LoadOptions& options = {});

}  // namespace synergy::io
