#include <synergy/core/kinematics.hpp>

#include <cmath>

#include <Eigen/Geometry>

namespace synergy {

KinematicsWorkspace::KinematicsWorkspace(const Chain& chain)
    : num_joints(chain.num_joints()), num_dofs(chain.num_dofs()), jacobian(3, chain.num_dofs()) {
  jacobian.setZero();
  for (auto& p : joint_position) p.setZero();
  for (auto& r : joint_rotation) r.setIdentity();
  for (auto& a : dof_axis) a.setZero();
}

Eigen::Matrix3d axis_angle(const Eigen::Vector3d& a, double theta) {
  const double c = std::cos(theta), s = std::sin(theta), v = 1.0 - c;
  Eigen::Matrix3d r;
  r << c + a.x() * a.x() * v, a.x() * a.y() * v - a.z() * s, a.x() * a.z() * v + a.y() * s,
      a.y() * a.x() * v + a.z() * s, c + a.y() * a.y() * v, a.y() * a.z() * v - a.x() * s,
      a.z() * a.x() * v - a.y() * s, a.z() * a.y() * v + a.x() * s, c + a.z() * a.z() * v;
  return r;
}

void forward_kinematics(const Chain& chain, KinematicsWorkspace& ws, const VectorQ& theta) {
  eigen_assert(theta.size() == chain.num_dofs());
  Eigen::Matrix3d rot = Eigen::Matrix3d::Identity();
  Eigen::Vector3d pos = Eigen::Vector3d::Zero();
  int k = 0;
  for (int j = 0; j < chain.num_joints(); ++j) {
    const Joint& joint = chain.joint(j);
    pos.noalias() += rot * joint.offset;
    ws.joint_position[static_cast<size_t>(j)] = pos;
    for (size_t d = 0; d < joint.dofs.size(); ++d, ++k) {
      const Eigen::Vector3d& a = chain.axis(k);
      const int i = chain.aligned_axis(k);
      if (i >= 0) {
        // Rotation about ±e_i: rot·R_i(θ) mixes only the two other columns of rot.
        const double sign = a[i];
        ws.dof_axis[static_cast<size_t>(k)] = sign * rot.col(i);
        const double c = std::cos(theta[k]), s = sign * std::sin(theta[k]);
        const int u = (i + 1) % 3, l = (i + 2) % 3;
        const Eigen::Vector3d cu = rot.col(u), cl = rot.col(l);
        rot.col(u) = c * cu + s * cl;
        rot.col(l) = c * cl - s * cu;
      } else {
        ws.dof_axis[static_cast<size_t>(k)].noalias() = rot * a;
        const Eigen::Matrix3d step = axis_angle(a, theta[k]);
        const Eigen::Matrix3d next = rot * step;
        rot = next;
      }
    }
    ws.joint_rotation[static_cast<size_t>(j)] = rot;
  }
  ws.end_rotation = rot;
  ws.end_effector.noalias() = pos + rot * chain.end_offset();
}

void forward_kinematics_and_jacobian(const Chain& chain, KinematicsWorkspace& ws, const VectorQ& theta) {
  forward_kinematics(chain, ws, theta);
  for (int k = 0; k < chain.num_dofs(); ++k) {
    const Eigen::Vector3d lever = ws.end_effector - ws.joint_position[static_cast<size_t>(chain.joint_of_dof(k))];
    ws.jacobian.col(k) = ws.dof_axis[static_cast<size_t>(k)].cross(lever);
  }
}

}  // namespace synergy
