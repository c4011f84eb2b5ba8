#include <synergy/core/motion.hpp>

#include <synergy/core/errors.hpp>

#include <cmath>
#include <set>
#include <stdexcept>

namespace synergy {

int Motion::frames() const {
  return roles.empty() ? 0 : static_cast<int>(positions.cols() / static_cast<Eigen::Index>(roles.size()));
}

double Motion::duration() const { return frames() > 1 ? (frames() - 1) / rate_hz : 0.0; }

void Motion::resize(int frame_count, std::vector<Role> point_roles) {
  roles = std::move(point_roles);
  positions.setZero(3, static_cast<Eigen::Index>(frame_count) * static_cast<Eigen::Index>(roles.size()));
  angles.resize(0, 0);
}

int Motion::role_index(Role role) const {
  for (size_t i = 0; i < roles.size(); ++i)
    if (roles[i] == role) return static_cast<int>(i);
  return -1;
}

Eigen::Vector3d Motion::end_effector(int frame) const {
  const int p = role_index(Role::EndEffector);
  if (p < 0) throw std::logic_error("motion '" + name + "' has no end effector");
  return point(frame, p);
}

std::string Motion::validate() const {
  if (!std::isfinite(rate_hz) || rate_hz <= 0.0) return "frame rate must be finite and > 0";
  if (roles.empty()) return "no points";
  std::set<Role> seen;
  for (const Role r : roles)
    if (!seen.insert(r).second) return "role '" + std::string(role_name(r)) + "' appears twice";
  if (positions.cols() % static_cast<Eigen::Index>(roles.size()) != 0)
    return "position columns are not a multiple of the point count";
  if (frames() == 0) return "no frames";
  if (!positions.allFinite()) return "non-finite position";
  if (angles.size() != 0) {
    if (angles.cols() != frames()) return "angle frames differ from position frames";
    if (!angles.allFinite()) return "non-finite joint angle";
    if (!dof_names.empty() && static_cast<Eigen::Index>(dof_names.size()) != angles.rows())
      return "DoF names differ from angle rows";
  }
  return {};
}

Motion Motion::slice(int first, int last) const {
  if (first < 0 || last >= frames() || first > last)
    throw InputError("motion '" + name + "': slice [" + std::to_string(first) + ", " +
                     std::to_string(last) + "] outside 0.." + std::to_string(frames() - 1));
  Motion out;
  out.name = name;
  out.rate_hz = rate_hz;
  out.roles = roles;
  out.dof_names = dof_names;
  out.tags = tags;
  const Eigen::Index p = points();
  out.positions = positions.middleCols(first * p, (last - first + 1) * p);
  if (angles.size() != 0) out.angles = angles.middleCols(first, last - first + 1);
  return out;
}

Eigen::VectorXd end_effector_speed(const Motion& motion) {
  const int n = motion.frames();
  Eigen::VectorXd speed = Eigen::VectorXd::Zero(n);
  if (n < 2) return speed;
  const int ee = motion.role_index(Role::EndEffector);
  if (ee < 0) throw InputError("motion '" + motion.name + "' has no end effector");
  for (int f = 0; f < n; ++f) {
    const int a = f == 0 ? 0 : f - 1, b = f == n - 1 ? n - 1 : f + 1;
    speed[f] = (motion.point(b, ee) - motion.point(a, ee)).norm() * motion.rate_hz / (b - a);
  }
  return speed;
}

}  // namespace synergy
