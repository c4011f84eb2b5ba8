// Biovision BVH reader: HIERARCHY (ROOT/JOINT/End Site, OFFSET, CHANNELS in any order and count)
// and MOTION (Frames, Frame Time, one line of values per frame). Rotations are degrees in the file,
// composed in the listed order (R = R_c1·R_c2·R_c3, intrinsic); a position channel sets that axis of
// the joint's translation (the OFFSET is its rest value), which is how real files with a non-zero
// root OFFSET use it. BVH states no unit: BvhOptions::metres_per_unit, or detection from the body
// height (detect_length_unit in io/skeleton.hpp). Malformed input throws IoError "file:line: problem".
#pragma once

#include <cstddef>
#include <string>
#include <string_view>

#include <synergy/io/skeleton.hpp>

namespace synergy::io {

struct BvhOptions {
  /// Metres per file unit (0.01 for centimetres); 0 detects it from the body height.
  double metres_per_unit = 0.0;
  /// Unwrap rotation channels across frames (unwrap_rotations).
  bool unwrap = true;
  /// Files larger than this are rejected before reading.
  std::size_t max_bytes = std::size_t{1} << 30;
  /// Deepest joint nesting accepted.
  int max_depth = 64;
  /// Most joints (including end sites) accepted.
  int max_joints = 4096;
  std::string validate() const;
};

/// Parses BVH text; `source` names it in errors.
Capture parse_bvh(std::string_view text, const std::string& source, const BvhOptions& options = {});
/// Reads and parses a BVH file.
Capture read_bvh(const std::string& path, const BvhOptions& options = {});

}  // namespace synergy::io
