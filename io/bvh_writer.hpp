// BVH export of any Motion (captured or synthesised), every frame kept. The hierarchy is a chain
// ROOT "trunk" (trunk-frame origin) → one joint per stored role, in storage order → End Site, each
// with three translation channels that replace its OFFSET (the first frame's pose, as assimp and
// read_bvh do): a joint's channels are its displacement from the previous point, so positions read
// back through read_bvh (with the same metres_per_unit) equal the motion's to rounding (17
// significant digits). BVH is Y up: the file's (X, Y, Z) are the trunk frame's (y left, z up,
// x forward), so viewers show the arm upright, and io/arm_extraction.hpp reads the file back into
// the trunk frame (joint names are the role names: its "synergy" convention).
#pragma once

#include <ostream>
#include <string>

#include <synergy/core/motion.hpp>

namespace synergy::io {

struct BvhWriteOptions {
  /// Metres per written unit (1 writes metres, 0.01 centimetres).
  double metres_per_unit = 1.0;
  std::string validate() const;
};

void write_motion_bvh(std::ostream& out, const Motion& motion, const BvhWriteOptions& options = {});
/// Writes atomically (temporary file and rename). Throws IoError.
void write_motion_bvh(const std::string& path, const Motion& motion, const BvhWriteOptions& options = {});

/// Joint names the writer gives each point (role names); the root is "trunk".
std::string bvh_joint_name(Role role);

}  // namespace synergy::io
