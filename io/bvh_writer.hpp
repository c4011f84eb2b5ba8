// BVH export. Two writers:
//
// * write_rig_bvh: a chain's motion as an animated skeleton (what Blender, assimp and game engines
//   expect): ROOT "trunk" with position channels (and three zero rotation channels), then one JOINT
//   per chain joint with rotation channels only, OFFSETs from the chain, an End Site at the chain's
//   end offset. A joint whose DoFs turn about distinct coordinate axes writes one channel per DoF in
//   the DoF order (value ±θ in degrees, then zero channels for the unused axes), so a curve editor
//   shows the chain's own angles; any other joint writes "Zrotation Xrotation Yrotation" from its
//   local rotation. Channels follow the BVH semantics: a joint's rotation is the product of its
//   channels' rotations in the order listed (intrinsic), in degrees, and it turns its children.
//   The captured and the synthesised motion of a run share this rig (apps/cmd_export.cpp).
//
// * write_motion_bvh: any Motion (captured or synthesised), every frame kept, as points. The hierarchy is a chain
// ROOT "trunk" (trunk-frame origin) → one joint per stored role, in storage order → End Site, each
// with three translation channels that replace its OFFSET (the first frame's pose, as assimp and
// read_bvh do): a joint's channels are its displacement from the previous point, so positions read
// back through read_bvh (with the same metres_per_unit) equal the motion's to rounding (17
// significant digits). BVH is Y up: the file's (X, Y, Z) are the trunk frame's (y left, z up,
// x forward), so viewers show the arm upright, and io/arm_extraction.hpp reads the file back into
// the trunk frame (joint names are the role names: its "synergy" convention).
#pragma once

#include <optional>
#include <ostream>
#include <string>
#include <string_view>

#include <synergy/core/motion.hpp>
#include <synergy/io/text_file.hpp>

namespace synergy::io {

struct BvhWriteOptions {
  /// Metres per written unit (1 writes metres, 0.01 centimetres).
  double metres_per_unit = 1.0;
  std::string validate() const;
};

/// Which axis of the written file is up. Y: BVH's convention, file (X, Y, Z) = trunk (y, z, x);
/// Z: the trunk frame as it is (x forward, y left, z up), for tools that import Z-up.
enum class BvhUp { Y, Z };
/// "y" / "z"; parse returns nullopt for anything else.
std::string_view bvh_up_name(BvhUp up);
std::optional<BvhUp> parse_bvh_up(std::string_view text);

struct BvhRigOptions {
  double metres_per_unit = 1.0;  ///< metres per written unit (0.01 writes centimetres)
  BvhUp up = BvhUp::Y;
  std::string validate() const;
};

/// A chain's motion for the rig writer: per frame the chain root's position (metres, trunk frame)
/// and the chain's joint angles (radians).
struct RigFrames {
  std::string name;
  double rate_hz = 100.0;
  Eigen::Matrix3Xd root;   ///< 3 × frames
  Eigen::MatrixXd angles;  ///< dofs × frames
  /// Empty when consistent with `chain` (sizes, finite values, rate), otherwise the problem.
  std::string validate(const Chain& chain) const;
};

/// Writes `frames` of `chain` as a rotation rig (see the top of this header). Throws IoError.
void write_rig_bvh(std::ostream& out, const Chain& chain, const RigFrames& frames, const BvhRigOptions& options = {});
/// Writes atomically (io/text_file.hpp: write_text_file_atomic, `existing` as there). Throws IoError.
void write_rig_bvh(const std::string& path, const Chain& chain, const RigFrames& frames,
                   const BvhRigOptions& options = {}, ExistingOutput existing = ExistingOutput::kReplace);

void write_motion_bvh(std::ostream& out, const Motion& motion, const BvhWriteOptions& options = {});
/// Writes atomically (io/text_file.hpp: write_text_file_atomic, `existing` as there). Throws IoError.
void write_motion_bvh(const std::string& path, const Motion& motion, const BvhWriteOptions& options = {},
                      ExistingOutput existing = ExistingOutput::kReplace);

/// Joint names the writer gives each point (role names); the root is "trunk".
std::string bvh_joint_name(Role role);

}  // namespace synergy::io
