#include <synergy/io/arm_extraction.hpp>

#include <algorithm>
#include <cctype>
#include <filesystem>
#include <optional>

#include <synergy/io/text_file.hpp>

namespace synergy::io {

std::vector<Role> ArmMapping::present() const {
  std::vector<Role> out;
  for (int r = 0; r < kRoleCount; ++r)
    if (joint[static_cast<std::size_t>(r)] >= 0) out.push_back(static_cast<Role>(r));
  return out;
}

std::vector<Role> ArmMapping::lacking() const {
  std::vector<Role> out;
  for (int r = 0; r < kRoleCount; ++r)
    if (joint[static_cast<std::size_t>(r)] < 0) out.push_back(static_cast<Role>(r));
  return out;
}

namespace {

/// "mixamorig:RightHand_End" → "righthandend": prefix up to ':' dropped, lower case, no '_', ' ', '-', '.'.
std::string normalise(const std::string& name) {
  std::string s = name.substr(name.find_last_of(':') == std::string::npos ? 0 : name.find_last_of(':') + 1);
  std::string out;
  for (const char c : s)
    if (c != '_' && c != ' ' && c != '-' && c != '.') out += static_cast<char>(std::tolower(static_cast<unsigned char>(c)));
  return out;
}

struct Convention {
  const char* name;
  // Role names without the side prefix; "" = none. `hand` is the joint whose end is the end effector.
  // Acclaim's wrist point is the start of rhand (where its rx rz flexion acts): the rwrist bone is
  // the distal forearm, carrying the forearm twist, so its start lies mid-forearm.
  const char* clavicle;
  const char* shoulder;
  const char* elbow;
  const char* wrist;
  const char* hand;
  bool short_prefix;  // "r"/"l" (Acclaim) rather than "right"/"left"
  bool unprefixed = false;     // names carry no side (synergy's own BVH export)
  const char* end_joint = "";  // a joint that is the end effector itself
};

constexpr Convention kConventions[] = {
    {"acclaim", "clavicle", "humerus", "radius", "hand", "hand", true},
    {"collar", "collar", "shoulder", "elbow", "wrist", "", false},
    {"shoulder-arm-forearm-hand", "shoulder", "arm", "forearm", "hand", "", false},
    {"upperarm-lowerarm", "shoulder", "upperarm", "lowerarm", "hand", "", false},
    // io/bvh_writer.hpp: one joint per role, named by role, under a root "trunk".
    {"synergy", "clavicle", "shoulder", "elbow", "wrist", "", false, true, "endeffector"},
};

class Finder {
 public:
  explicit Finder(const Skeleton& s) : s_(s) {
    for (int i = 0; i < s.num_joints(); ++i) names_.push_back(s.joint(i).end_site ? std::string() : normalise(s.joint(i).name));
  }
  int find(const std::string& normalised) const {
    if (normalised.empty()) return -1;
    for (std::size_t i = 0; i < names_.size(); ++i)
      if (names_[i] == normalised) return static_cast<int>(i);
    return -1;
  }
  const std::string& name(int i) const { return names_[static_cast<std::size_t>(i)]; }

 private:
  const Skeleton& s_;
  std::vector<std::string> names_;
};

struct Found {
  const Convention* convention = nullptr;
  std::array<int, kRoleCount> joint{-1, -1, -1, -1, -1};
  int hand = -1;
};

std::optional<Found> match(const Finder& f, const Convention& c, Side side) {
  const std::string p = c.unprefixed     ? ""
                        : c.short_prefix ? (side == Side::Right ? "r" : "l")
                                         : (side == Side::Right ? "right" : "left");
  const auto get = [&](const char* n) { return *n ? f.find(p + n) : -1; };
  Found out;
  out.convention = &c;
  out.joint[static_cast<std::size_t>(Role::Shoulder)] = get(c.shoulder);
  out.joint[static_cast<std::size_t>(Role::Elbow)] = get(c.elbow);
  if (out.joint[1] < 0 || out.joint[2] < 0) return std::nullopt;
  out.joint[static_cast<std::size_t>(Role::Clavicle)] = get(c.clavicle);
  out.joint[static_cast<std::size_t>(Role::Wrist)] = get(c.wrist);
  out.hand = *c.hand ? get(c.hand) : out.joint[static_cast<std::size_t>(Role::Wrist)];
  if (*c.end_joint) out.joint[static_cast<std::size_t>(Role::EndEffector)] = get(c.end_joint);
  return out;
}

/// The point at the end of the hand segment: an end site, a "…End" joint, the middle/index finger
/// base, any finger other than the thumb, in that order of preference.
int end_of_hand(const Skeleton& s, const Finder& f, int hand) {
  const auto& kids = s.children(hand);
  const auto pick = [&](auto&& pred) {
    for (const int k : kids)
      if (pred(k)) return k;
    return -1;
  };
  const auto has = [&](int k, const char* w) { return f.name(k).find(w) != std::string::npos; };
  int e = pick([&](int k) { return s.joint(k).end_site; });
  if (e < 0) e = pick([&](int k) { const std::string& n = f.name(k); return n.size() >= 3 && n.compare(n.size() - 3, 3, "end") == 0; });
  if (e < 0) e = pick([&](int k) { return has(k, "middle"); });
  if (e < 0) e = pick([&](int k) { return has(k, "index"); });
  if (e < 0) e = pick([&](int k) { return has(k, "finger"); });
  if (e < 0) e = pick([&](int k) { return !has(k, "thumb"); });
  return e;
}

int explicit_joint(const Skeleton& s, const std::string& name, const char* what) {
  if (name.empty()) return -2;
  const int j = s.find(name);
  if (j < 0) throw IoError(where(s.name(), 0, std::string("explicit ") + what + " joint '" + name + "' is not in the skeleton"));
  return j;
}

}  // namespace

ArmMapping find_arm(const Skeleton& s, const ArmOptions& o) {
  const Finder f(s);
  const char* side_name = o.side == Side::Right ? "right" : "left";
  std::optional<Found> found;
  for (const Convention& c : kConventions)
    if ((found = match(f, c, o.side))) break;
  ArmMapping m;
  m.side = o.side;
  int hand = -1;
  if (found) {
    m.convention = found->convention->name;
    m.joint = found->joint;
    hand = found->hand;
  }
  const std::string* overrides[kRoleCount] = {&o.clavicle, &o.shoulder, &o.elbow, &o.wrist, &o.end_effector};
  const char* role_names[kRoleCount] = {"clavicle", "shoulder", "elbow", "wrist", "end effector"};
  bool any_override = false;
  for (int r = 0; r < kRoleCount; ++r) {
    const int j = explicit_joint(s, *overrides[r], role_names[r]);
    if (j == -2) continue;
    m.joint[static_cast<std::size_t>(r)] = j;
    any_override = true;
  }
  if (any_override) m.convention = found ? m.convention + "+explicit" : "explicit";
  if (m.joint_of(Role::Shoulder) < 0 || m.joint_of(Role::Elbow) < 0)
    throw IoError(where(s.name(), 0, std::string("no ") + side_name +
                                         " arm found: no joint names match rhumerus/rradius, RightShoulder/RightElbow, "
                                         "RightArm/RightForeArm or RightUpperArm/RightLowerArm (with any prefix); "
                                         "name the joints explicitly"));
  if (hand < 0 || !o.wrist.empty()) hand = m.joint_of(Role::Wrist);
  if (o.end_effector.empty() && hand >= 0 && m.joint_of(Role::EndEffector) < 0)
    m.joint[static_cast<std::size_t>(Role::EndEffector)] = end_of_hand(s, f, hand);
  // The roles must follow one another down the tree.
  int prev = -1;
  for (int r = 0; r < kRoleCount; ++r) {
    const int j = m.joint[static_cast<std::size_t>(r)];
    if (j < 0) continue;
    if (prev >= 0 && !s.is_ancestor(prev, j))
      throw IoError(where(s.name(), 0, std::string(role_names[r]) + " joint '" + s.joint(j).name +
                                           "' is not below '" + s.joint(prev).name + "' in the hierarchy"));
    prev = j;
  }
  const int first = m.joint_of(Role::Clavicle) >= 0 ? m.joint_of(Role::Clavicle) : m.joint_of(Role::Shoulder);
  m.trunk = o.trunk.empty() ? s.joint(first).parent : explicit_joint(s, o.trunk, "trunk");
  if (m.trunk < 0) throw IoError(where(s.name(), 0, "the arm's first joint '" + s.joint(first).name + "' has no parent to carry the trunk frame"));
  if (m.trunk != first && !s.is_ancestor(m.trunk, first))
    throw IoError(where(s.name(), 0, "trunk joint '" + s.joint(m.trunk).name + "' is not above the arm"));
  // Arm joints: from the first role joint down to the end effector's parent.
  const int last = m.joint_of(Role::EndEffector) >= 0 ? s.joint(m.joint_of(Role::EndEffector)).parent : prev;
  for (int j = last; j >= 0; j = s.joint(j).parent) {
    m.arm_joints.push_back(j);
    if (j == first) break;
  }
  std::reverse(m.arm_joints.begin(), m.arm_joints.end());

  // Trunk frame from the rest pose: up = world up, left = towards the other shoulder (or away from
  // this one), both fixed in the trunk joint's frame.
  SkeletonPose rest;
  evaluate_rest_pose(s, rest);
  const auto P = [&](int j) { return rest.position[static_cast<std::size_t>(j)]; };
  // Legal but suspicious: an arm segment of zero length in the rest pose (a zero-length or
  // zero-direction ASF bone, a zero BVH offset) gives a degenerate chain; say so.
  for (int r = 1, from = m.joint[0]; r < kRoleCount; ++r) {
    const int to = m.joint[static_cast<std::size_t>(r)];
    if (to < 0) continue;
    if (from >= 0 && (P(to) - P(from)).norm() < 1e-4)
      m.warnings.push_back(where(s.name(), 0, std::string("warning: the arm segment from the ") + role_names[r - 1] +
                                                  " '" + s.joint(from).name + "' to the " + role_names[r] + " '" +
                                                  s.joint(to).name + "' has zero length in the rest pose"));
    from = to;
  }
  const Eigen::Vector3d up = Eigen::Vector3d::Unit(s.up_axis());
  Eigen::Vector3d left;
  const Side other_side = o.side == Side::Right ? Side::Left : Side::Right;
  std::optional<Found> other;
  if (found && !found->convention->unprefixed) other = match(f, *found->convention, other_side);
  const int this_shoulder = m.joint_of(Role::Shoulder);
  if (other) {
    left = P(other->joint[1]) - P(this_shoulder);
    if (o.side == Side::Left) left = -left;
  } else {
    left = P(m.trunk) - P(this_shoulder);
    if (o.side == Side::Left) left = -left;
  }
  left -= left.dot(up) * up;
  if (left.norm() < 1e-9)
    throw IoError(where(s.name(), 0, "cannot build the trunk frame: the shoulders are not apart across the body at rest"));
  left.normalize();
  Eigen::Matrix3d axes;
  axes.col(0) = left.cross(up);
  axes.col(1) = left;
  axes.col(2) = up;
  const Eigen::Matrix3d& Wt = rest.rotation[static_cast<std::size_t>(m.trunk)];
  m.axes_in_trunk = Wt.transpose() * axes;
  const int clav = m.joint_of(Role::Clavicle);
  const Eigen::Vector3d origin = (o.origin_at_clavicle && clav >= 0) ? P(clav) : P(m.trunk);
  m.origin_in_trunk = Wt.transpose() * (origin - P(m.trunk));
  return m;
}

Motion extract_arm(const Capture& c, const ArmMapping& m) {
  const Skeleton& s = c.skeleton;
  Motion out;
  out.name = std::filesystem::path(c.motion.source).stem().string();
  out.rate_hz = c.motion.rate_hz;
  const std::vector<Role> roles = m.present();
  const int frames = c.motion.frames();
  if (frames < 1) throw IoError(where(c.motion.source, 0, "no frames"));
  out.resize(frames, roles);
  std::vector<Channel> dofs;
  for (const int j : m.arm_joints)
    for (const Channel& ch : s.joint(j).channels)
      if (is_rotation(ch.type)) {
        dofs.push_back(ch);
        out.dof_names.push_back(s.joint(j).name + "." + std::string(channel_type_name(ch.type)));
      }
  out.angles.resize(static_cast<Eigen::Index>(dofs.size()), frames);
  SkeletonPose pose;
  pose.resize(s.num_joints());
  const auto t = static_cast<std::size_t>(m.trunk);
  for (int f = 0; f < frames; ++f) {
    const auto col = c.motion.values.col(f);
    evaluate_pose(s, std::span<const double>(col.data(), static_cast<std::size_t>(col.size())), pose);
    const Eigen::Matrix3d R = pose.rotation[t] * m.axes_in_trunk;
    const Eigen::Vector3d o = pose.position[t] + pose.rotation[t] * m.origin_in_trunk;
    for (std::size_t p = 0; p < roles.size(); ++p)
      out.point(f, static_cast<int>(p)) = R.transpose() * (pose.position[static_cast<std::size_t>(m.joint_of(roles[p]))] - o);
    for (std::size_t k = 0; k < dofs.size(); ++k) out.angles(static_cast<Eigen::Index>(k), f) = col[dofs[k].index];
  }
  out.tags["source"] = c.motion.source;
  out.tags["skeleton"] = s.name();
  out.tags["arm"] = m.side == Side::Right ? "right" : "left";
  out.tags["convention"] = m.convention;
  out.tags["trunk_joint"] = s.joint(m.trunk).name;
  out.tags["unit"] = c.unit;
  for (const Role r : roles) out.tags["joint." + std::string(role_name(r))] = s.joint(m.joint_of(r)).name;
  std::string lacking;
  for (const Role r : m.lacking()) lacking += (lacking.empty() ? "" : ",") + std::string(role_name(r));
  out.tags["lacking_roles"] = lacking;
  if (!m.warnings.empty()) {
    std::string text;
    for (const std::string& w : m.warnings) text += (text.empty() ? "" : "\n") + w;
    out.tags["warnings"] = text;
  }
  if (const std::string e = out.validate(); !e.empty()) throw IoError(where(c.motion.source, 0, "extracted arm: " + e));
  return out;
}

Motion extract_arm(const Capture& capture, const ArmOptions& options) {
  return extract_arm(capture, find_arm(capture.skeleton, options));
}

}  // namespace synergy::io
