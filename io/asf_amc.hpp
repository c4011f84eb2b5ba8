// Acclaim ASF skeleton and AMC motion reader (CMU, HDM05). Lengths: metres = value·(1/length)·0.0254
// with `length` from the ASF :units block (0.45 in CMU/HDM05 gives ≈1.7 m bodies). Each bone becomes
// a skeleton joint at the bone's start whose rotation is C·M·C⁻¹ (C from "axis" in its order, M from
// the dofs, first listed applied first), its children placed at start + W·(length·direction); leaf
// bones get an end site at their end. AMC frames are numbered from 1; rotations are unwrapped
// across frames. Malformed input throws IoError "file:line: problem".
#pragma once

#include <cstddef>
#include <string>
#include <string_view>
#include <vector>

#include <synergy/io/skeleton.hpp>

namespace synergy::io {

struct AsfOptions {
  /// Metres per file unit; 0 takes it from the :units length (metres = value·(1/length)·0.0254).
  double metres_per_unit = 0.0;
  std::size_t max_bytes = std::size_t{64} << 20;
  int max_bones = 1024;
  int max_depth = 64;
  std::string validate() const;
};

/// Where an AMC line's values go: bone name and its first column, in the line's value order.
struct AmcBone {
  std::string name;
  int first_column = 0;
  int count = 0;
};

struct AsfSkeleton {
  Skeleton skeleton;
  std::vector<AmcBone> amc_bones;  ///< "root" first, then every bone with dofs
  double metres_per_unit = 1.0;
  std::string unit;             ///< e.g. "length 0.45 (0.0564444 m per unit)"
  bool degrees = true;          ///< angle unit of the ASF
};

AsfSkeleton parse_asf(std::string_view text, const std::string& source, const AsfOptions& options = {});
AsfSkeleton read_asf(const std::string& path, const AsfOptions& options = {});

struct AmcOptions {
  /// Frames per second; AMC files do not say. 0 takes a trailing "_<rate>" from the file name
  /// (HDM05 "..._120.amc"), else 120 Hz (CMU and HDM05 capture rate).
  double rate_hz = 0.0;
  bool unwrap = true;
  std::size_t max_bytes = std::size_t{1} << 30;
  std::string validate() const;
};

/// Parses AMC text against its skeleton; every frame must give every bone with dofs exactly once.
Capture parse_amc(std::string_view text, const std::string& source, const AsfSkeleton& asf,
                  const AmcOptions& options = {});
Capture read_amc(const std::string& path, const AsfSkeleton& asf, const AmcOptions& options = {});

}  // namespace synergy::io
