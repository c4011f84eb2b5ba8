// The rotation-rig BVH writer (io/bvh_writer.hpp): a chain's joints as BVH joints with rotation
// channels, so that a viewer animates a skeleton rather than a cloud of translated points.
#include <synergy/io/bvh_writer.hpp>

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdio>
#include <numbers>
#include <sstream>
#include <vector>

#include <Eigen/Geometry>

#include <synergy/core/errors.hpp>
#include <synergy/core/kinematics.hpp>
#include <synergy/io/text_file.hpp>

namespace synergy::io {
namespace {

constexpr double kDegPerRad = 180.0 / std::numbers::pi;

void put(std::ostream& out, double x) {
  char buf[32];
  std::snprintf(buf, sizeof buf, "%.17g", x == 0.0 ? 0.0 : x);
  out << buf;
}

/// File axes from trunk axes: file = P · trunk.
Eigen::Matrix3d file_from_trunk(BvhUp up) {
  Eigen::Matrix3d p = Eigen::Matrix3d::Identity();
  if (up == BvhUp::Y) p << 0, 1, 0, 0, 0, 1, 1, 0, 0;  // (X, Y, Z) = (y, z, x)
  return p;
}

/// How one joint's rotation is written.
struct JointChannels {
  std::array<int, 3> axis{2, 0, 1};         ///< file axis of each channel (0 = X, 1 = Y, 2 = Z)
  std::array<int, 3> dof{-1, -1, -1};       ///< chain DoF of each channel, −1 for a zero channel
  std::array<double, 3> sign{1.0, 1.0, 1.0};
  bool euler = true;                        ///< decompose the local rotation as Z·X·Y
};

JointChannels plan_channels(const Chain& chain, int joint, const Eigen::Matrix3d& p) {
  JointChannels jc;
  const int first = chain.first_dof(joint);
  const int count = static_cast<int>(chain.joint(joint).dofs.size());
  std::array<bool, 3> used{false, false, false};
  for (int d = 0; d < count; ++d) {
    const Eigen::Vector3d a = p * chain.axis(first + d);
    int aligned = -1;
    for (int c = 0; c < 3; ++c)
      if (std::abs(a[c]) == 1.0 && a[(c + 1) % 3] == 0.0 && a[(c + 2) % 3] == 0.0) aligned = c;
    if (aligned < 0 || used[static_cast<std::size_t>(aligned)]) return JointChannels{};  // Euler fallback
    used[static_cast<std::size_t>(aligned)] = true;
    jc.axis[static_cast<std::size_t>(d)] = aligned;
    jc.dof[static_cast<std::size_t>(d)] = first + d;
    jc.sign[static_cast<std::size_t>(d)] = a[aligned];
  }
  int slot = count;
  for (int c = 0; c < 3; ++c)
    if (!used[static_cast<std::size_t>(c)]) jc.axis[static_cast<std::size_t>(slot++)] = c;
  jc.euler = false;
  return jc;
}

/// R = Rz(a)·Rx(b)·Ry(c): (a, b, c) in radians, each moved by whole turns to lie within half a turn
/// of `previous` so that curves do not jump by 360°.
Eigen::Vector3d zxy_angles(const Eigen::Matrix3d& r, const Eigen::Vector3d& previous) {
  const double sb = std::clamp(r(2, 1), -1.0, 1.0);
  const double b = std::asin(sb);
  double a = 0.0, c = 0.0;
  if (std::sqrt(r(2, 0) * r(2, 0) + r(2, 2) * r(2, 2)) > 1e-12) {
    a = std::atan2(-r(0, 1), r(1, 1));
    c = std::atan2(-r(2, 0), r(2, 2));
  } else {  // gimbal lock: only a + c (or a − c) is defined; put it all in a
    a = std::atan2(r(1, 0), r(0, 0));
  }
  Eigen::Vector3d out(a, b, c);
  for (int i = 0; i < 3; ++i) {
    const double turns = std::round((previous[i] - out[i]) / (2.0 * std::numbers::pi));
    out[i] += turns * 2.0 * std::numbers::pi;
  }
  return out;
}

const char* axis_letter(int axis) { return axis == 0 ? "X" : axis == 1 ? "Y" : "Z"; }

}  // namespace

std::string_view bvh_up_name(BvhUp up) { return up == BvhUp::Y ? "y" : "z"; }

std::optional<BvhUp> parse_bvh_up(std::string_view text) {
  if (text == "y" || text == "Y") return BvhUp::Y;
  if (text == "z" || text == "Z") return BvhUp::Z;
  return std::nullopt;
}

std::string BvhRigOptions::validate() const {
  if (!std::isfinite(metres_per_unit) || metres_per_unit <= 0.0)
    return "metres_per_unit must be finite and > 0, got " + std::to_string(metres_per_unit);
  return {};
}

std::string RigFrames::validate(const Chain& chain) const {
  if (!std::isfinite(rate_hz) || rate_hz <= 0.0) return "frame rate must be finite and > 0";
  if (angles.cols() < 1) return "no frames";
  if (angles.rows() != chain.num_dofs())
    return std::to_string(angles.rows()) + " angles per frame, chain '" + chain.name() + "' has " +
           std::to_string(chain.num_dofs()) + " DoFs";
  if (root.cols() != angles.cols())
    return std::to_string(root.cols()) + " root positions for " + std::to_string(angles.cols()) + " frames";
  if (!angles.allFinite()) return "an angle is not finite";
  if (!root.allFinite()) return "a root position is not finite";
  return {};
}

void write_rig_bvh(std::ostream& out, const Chain& chain, const RigFrames& frames, const BvhRigOptions& options) {
  const std::string what = "BVH rig writer: motion '" + frames.name + "'";
  if (const std::string e = options.validate(); !e.empty()) throw IoError(what + ": " + e);
  if (const std::string e = frames.validate(chain); !e.empty()) throw IoError(what + ": " + e);
  const Eigen::Matrix3d p = file_from_trunk(options.up);
  const double k = 1.0 / options.metres_per_unit;
  const int joints = chain.num_joints();
  std::string root_name = "trunk";
  for (int j = 0; j < joints; ++j)
    if (chain.joint(j).name == root_name) root_name = "trunk_root";

  std::vector<JointChannels> plan;
  for (int j = 0; j < joints; ++j) plan.push_back(plan_channels(chain, j, p));

  const auto indent = [](int depth) { return std::string(static_cast<std::size_t>(depth), '\t'); };
  const auto vec = [&](const Eigen::Vector3d& v) {
    for (int c = 0; c < 3; ++c) {
      out << ' ';
      put(out, v[c]);
    }
  };
  out << "HIERARCHY\nROOT " << root_name << "\n{\n\tOFFSET 0 0 0\n"
      << "\tCHANNELS 6 Xposition Yposition Zposition Zrotation Xrotation Yrotation\n";
  for (int j = 0; j < joints; ++j) {
    const std::string in = indent(j + 1);
    const JointChannels& jc = plan[static_cast<std::size_t>(j)];
    out << in << "JOINT " << chain.joint(j).name << "\n" << in << "{\n" << in << "\tOFFSET";
    vec(p * chain.joint(j).offset * k);
    out << "\n" << in << "\tCHANNELS 3";
    for (const int a : jc.axis) out << ' ' << axis_letter(a) << "rotation";
    out << "\n";
  }
  const std::string in = indent(joints + 1);
  out << in << "End Site\n" << in << "{\n" << in << "\tOFFSET";
  vec(p * chain.end_offset() * k);
  out << "\n" << in << "}\n";
  for (int j = joints; j >= 0; --j) out << indent(j) << "}\n";

  const int count = static_cast<int>(frames.angles.cols());
  out << "MOTION\nFrames: " << count << "\nFrame Time: ";
  put(out, 1.0 / frames.rate_hz);
  out << "\n";
  std::vector<Eigen::Vector3d> previous(static_cast<std::size_t>(joints), Eigen::Vector3d::Zero());
  for (int f = 0; f < count; ++f) {
    const Eigen::Vector3d root = p * frames.root.col(f) * k;
    for (int c = 0; c < 3; ++c) {
      if (c > 0) out << ' ';
      put(out, root[c]);
    }
    out << " 0 0 0";
    for (int j = 0; j < joints; ++j) {
      const JointChannels& jc = plan[static_cast<std::size_t>(j)];
      std::array<double, 3> value{0.0, 0.0, 0.0};
      if (jc.euler) {
        Eigen::Matrix3d local = Eigen::Matrix3d::Identity();
        const int first = chain.first_dof(j);
        for (int d = 0; d < static_cast<int>(chain.joint(j).dofs.size()); ++d)
          local = local * axis_angle(chain.axis(first + d), frames.angles(first + d, f));
        const Eigen::Vector3d zxy = zxy_angles(p * local * p.transpose(), previous[static_cast<std::size_t>(j)]);
        previous[static_cast<std::size_t>(j)] = zxy;
        value = {zxy[0], zxy[1], zxy[2]};
      } else {
        for (int c = 0; c < 3; ++c)
          if (jc.dof[static_cast<std::size_t>(c)] >= 0)
            value[static_cast<std::size_t>(c)] =
                jc.sign[static_cast<std::size_t>(c)] * frames.angles(jc.dof[static_cast<std::size_t>(c)], f);
      }
      for (const double v : value) {
        out << ' ';
        put(out, v * kDegPerRad);
      }
    }
    out << "\n";
  }
}

void write_rig_bvh(const std::string& path, const Chain& chain, const RigFrames& frames, const BvhRigOptions& options,
                   ExistingOutput existing) {
  std::ostringstream out;
  write_rig_bvh(out, chain, frames, options);
  write_text_file_atomic(path, out.str(), existing);
}

}  // namespace synergy::io
