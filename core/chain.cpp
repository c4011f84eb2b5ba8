#include <synergy/core/chain.hpp>

#include <charconv>
#include <cmath>
#include <cstdio>
#include <numbers>
#include <set>
#include <sstream>

#include <synergy/core/validation.hpp>

namespace synergy {
namespace {

constexpr double kDeg = std::numbers::pi / 180.0;

bool finite(const Eigen::Vector3d& v) { return v.allFinite(); }

// Names appear as single words in the text format, so they may not contain blanks or '#'.
bool plain_word(const std::string& s) {
  if (s.empty()) return false;
  for (const char c : s)
    if (c == ' ' || c == '\t' || c == '\r' || c == '\n' || c == '#') return false;
  return true;
}

}  // namespace

std::string_view role_name(Role role) {
  switch (role) {
    case Role::Clavicle: return "clavicle";
    case Role::Shoulder: return "shoulder";
    case Role::Elbow: return "elbow";
    case Role::Wrist: return "wrist";
    case Role::EndEffector: return "end_effector";
  }
  return "unknown";
}

std::optional<Role> parse_role(std::string_view text) {
  if (text == "clavicle") return Role::Clavicle;
  if (text == "shoulder") return Role::Shoulder;
  if (text == "elbow") return Role::Elbow;
  if (text == "wrist") return Role::Wrist;
  if (text == "end_effector" || text == "hand" || text == "ee") return Role::EndEffector;
  return std::nullopt;
}

Chain::Chain(std::string name, std::vector<Joint> joints, Eigen::Vector3d end_offset)
    : name_(std::move(name)), joints_(std::move(joints)), end_offset_(std::move(end_offset)) {
  const auto where = [&](size_t j) {
    return "chain '" + name_ + "', joint " + std::to_string(j + 1) + " ('" + joints_[j].name + "')";
  };
  if (!plain_word(name_)) throw ChainError("chain name '" + name_ + "' must be one word without '#'");
  if (joints_.empty()) throw ChainError("chain '" + name_ + "': no joints");
  if (joints_.size() > static_cast<size_t>(kMaxJoints))
    throw ChainError("chain '" + name_ + "': " + std::to_string(joints_.size()) +
                     " joints, at most " + std::to_string(kMaxJoints) + " supported");
  if (!finite(end_offset_)) throw ChainError("chain '" + name_ + "': end-effector offset is not finite");
  std::set<std::string> names;
  std::set<Role> roles;
  for (size_t j = 0; j < joints_.size(); ++j) {
    Joint& joint = joints_[j];
    if (!plain_word(joint.name)) throw ChainError(where(j) + ": joint name must be one word without '#'");
    if (!names.insert(joint.name).second) throw ChainError(where(j) + ": duplicate joint name");
    if (joint.role == Role::EndEffector)
      throw ChainError(where(j) + ": role end_effector is reserved for the chain's end point");
    if (!roles.insert(joint.role).second)
      throw ChainError(where(j) + ": role '" + std::string(role_name(joint.role)) + "' used twice");
    if (!finite(joint.offset)) throw ChainError(where(j) + ": offset is not finite");
    if (joint.dofs.empty() || joint.dofs.size() > 3)
      throw ChainError(where(j) + ": " + std::to_string(joint.dofs.size()) + " DoFs, a joint has 1 to 3");
    first_dof_.push_back(num_dofs_);
    for (size_t d = 0; d < joint.dofs.size(); ++d) {
      Dof& dof = joint.dofs[d];
      const std::string dwhere = where(j) + ", DoF " + std::to_string(d + 1) + " ('" + dof.name + "')";
      if (!plain_word(dof.name)) throw ChainError(dwhere + ": DoF name must be one word without '#'");
      const double norm = dof.axis.norm();
      if (!std::isfinite(norm) || norm < 1e-9) throw ChainError(dwhere + ": axis is zero or not finite");
      if (std::abs(norm - 1.0) > 1e-12) dof.axis /= norm;
      if (!std::isfinite(dof.lower) || !std::isfinite(dof.upper) || dof.lower > dof.upper)
        throw ChainError(dwhere + ": limits [" + exact_number(dof.lower) + ", " + exact_number(dof.upper) +
                         "] are not finite and ordered");
      axes_.push_back(dof.axis);
      int aligned = -1;
      for (int c = 0; c < 3; ++c)
        if (std::abs(dof.axis[c]) == 1.0 && dof.axis[(c + 1) % 3] == 0.0 && dof.axis[(c + 2) % 3] == 0.0) aligned = c;
      aligned_.push_back(aligned);
      joint_of_dof_.push_back(static_cast<int>(j));
      ++num_dofs_;
    }
    if (num_dofs_ > kMaxDofs)
      throw ChainError("chain '" + name_ + "': more than " + std::to_string(kMaxDofs) + " DoFs");
  }
  lower_.resize(num_dofs_);
  upper_.resize(num_dofs_);
  for (int k = 0; k < num_dofs_; ++k) {
    lower_[k] = dof(k).lower;
    upper_[k] = dof(k).upper;
  }
}

const Dof& Chain::dof(int k) const {
  const int j = joint_of_dof(k);
  return joints_[static_cast<size_t>(j)].dofs[static_cast<size_t>(k - first_dof(j))];
}

std::string Chain::dof_label(int k) const {
  return joint(joint_of_dof(k)).name + "." + dof(k).name;
}

void Chain::clamp(VectorQ& theta) const { theta = theta.cwiseMax(lower_).cwiseMin(upper_); }

Role Chain::point_role(int point) const {
  return point < num_joints() ? joint(point).role : Role::EndEffector;
}

double Chain::reach() const {
  double total = end_offset_.norm();
  for (size_t j = 1; j < joints_.size(); ++j) total += joints_[j].offset.norm();
  return total;
}

std::string ArmDimensions::validate() const { return check_option_ranges(*this); }

Chain default_arm_chain(const ArmDimensions& dims) {
  if (const std::string err = dims.validate(); !err.empty())
    throw ChainError("arm dimensions: " + err);
  // Right arm in the trunk frame (x forward, y left, z up); the left arm is its mirror image in
  // the sagittal plane: offsets flip y, rotation axes a map to −diag(1,−1,1)·a.
  const double side = dims.right ? 1.0 : -1.0;
  const auto axis = [&](double x, double y, double z) {
    return dims.right ? Eigen::Vector3d(x, y, z) : Eigen::Vector3d(-x, y, -z);
  };
  const auto dof = [&](std::string name, Eigen::Vector3d a, double lo_deg, double hi_deg) {
    return Dof{std::move(name), a, lo_deg * kDeg, hi_deg * kDeg};
  };
  std::vector<Joint> joints;
  joints.push_back({"clavicle", Role::Clavicle, Eigen::Vector3d::Zero(),
                    {dof("elevation", axis(-1, 0, 0), -10, 45), dof("protraction", axis(0, 0, 1), -25, 30)}});
  joints.push_back({"shoulder", Role::Shoulder, Eigen::Vector3d(0, -side * dims.clavicle, 0),
                    {dof("flexion", axis(0, -1, 0), -60, 180), dof("abduction", axis(-1, 0, 0), -40, 180),
                     dof("rotation", axis(0, 0, 1), -70, 90)}});
  joints.push_back({"elbow", Role::Elbow, Eigen::Vector3d(0, 0, -dims.upper_arm),
                    {dof("flexion", axis(0, -1, 0), 0, 150)}});
  joints.push_back({"wrist", Role::Wrist, Eigen::Vector3d(0, 0, -dims.forearm),
                    {dof("flexion", axis(0, -1, 0), -70, 80)}});
  return Chain(dims.right ? "default_right_arm" : "default_left_arm", std::move(joints),
               Eigen::Vector3d(0, 0, -dims.hand));
}

namespace {

struct LineReader {
  std::string_view source;
  int line = 0;
  [[noreturn]] void fail(const std::string& what) const {
    throw ChainError(std::string(source) + ":" + std::to_string(line) + ": " + what);
  }
};

std::vector<std::string_view> split_words(std::string_view s) {
  std::vector<std::string_view> words;
  size_t i = 0;
  while (i < s.size()) {
    while (i < s.size() && (s[i] == ' ' || s[i] == '\t' || s[i] == '\r')) ++i;
    size_t j = i;
    while (j < s.size() && s[j] != ' ' && s[j] != '\t' && s[j] != '\r') ++j;
    if (j > i) words.push_back(s.substr(i, j - i));
    i = j;
  }
  return words;
}

double parse_number(const LineReader& r, std::string_view word, const char* what) {
  double value = 0.0;
  const auto [ptr, ec] = std::from_chars(word.data(), word.data() + word.size(), value);
  if (ec != std::errc() || ptr != word.data() + word.size() || !std::isfinite(value))
    r.fail(std::string("bad ") + what + " '" + std::string(word) + "' (expected a finite number)");
  return value;
}

Eigen::Vector3d parse_vec(const LineReader& r, const std::vector<std::string_view>& w, size_t at,
                          const char* what) {
  if (w.size() < at + 3) r.fail(std::string(what) + " needs three numbers");
  return {parse_number(r, w[at], what), parse_number(r, w[at + 1], what), parse_number(r, w[at + 2], what)};
}

}  // namespace

Chain parse_chain(std::string_view text, std::string_view source) {
  LineReader r{source, 0};
  std::string name = "chain";
  std::vector<Joint> joints;
  std::optional<Eigen::Vector3d> end;
  bool named = false;
  if (text.size() > (1u << 20)) throw ChainError(std::string(source) + ": chain text over 1 MiB");
  size_t pos = 0;
  while (pos <= text.size()) {
    const size_t nl = text.find('\n', pos);
    std::string_view line = text.substr(pos, nl == std::string_view::npos ? std::string_view::npos : nl - pos);
    pos = nl == std::string_view::npos ? text.size() + 1 : nl + 1;
    ++r.line;
    if (const size_t hash = line.find('#'); hash != std::string_view::npos) line = line.substr(0, hash);
    const auto w = split_words(line);
    if (w.empty()) continue;
    const std::string_view key = w[0];
    if (key == "chain") {
      if (w.size() != 2) r.fail("'chain' takes one name");
      if (named) r.fail("'chain' given twice");
      name = std::string(w[1]);
      named = true;
    } else if (key == "joint") {
      // joint NAME role ROLE offset X Y Z
      if (w.size() != 8 || w[2] != "role" || w[4] != "offset")
        r.fail("expected 'joint NAME role ROLE offset X Y Z'");
      if (joints.size() >= static_cast<size_t>(kMaxJoints))
        r.fail("more than " + std::to_string(kMaxJoints) + " joints");
      const auto role = parse_role(w[3]);
      if (!role) r.fail("unknown role '" + std::string(w[3]) + "' (clavicle, shoulder, elbow, wrist)");
      joints.push_back({std::string(w[1]), *role, parse_vec(r, w, 5, "offset"), {}});
    } else if (key == "dof") {
      // dof NAME axis X Y Z limits LO HI      (degrees)   |  limits_rad LO HI  (radians)
      if (joints.empty()) r.fail("'dof' before any 'joint'");
      if (w.size() != 9 || w[2] != "axis" || (w[6] != "limits" && w[6] != "limits_rad"))
        r.fail("expected 'dof NAME axis X Y Z limits LO HI' (degrees) or 'limits_rad LO HI'");
      if (joints.back().dofs.size() >= 3) r.fail("joint '" + joints.back().name + "' has more than 3 DoFs");
      const double scale = w[6] == "limits" ? kDeg : 1.0;
      Dof dof{std::string(w[1]), parse_vec(r, w, 3, "axis"), parse_number(r, w[7], "lower limit") * scale,
              parse_number(r, w[8], "upper limit") * scale};
      joints.back().dofs.push_back(std::move(dof));
    } else if (key == "end_effector") {
      if (w.size() != 5 || w[1] != "offset") r.fail("expected 'end_effector offset X Y Z'");
      if (end) r.fail("'end_effector' given twice");
      end = parse_vec(r, w, 2, "end_effector offset");
    } else {
      r.fail("unknown keyword '" + std::string(key) + "' (chain, joint, dof, end_effector)");
    }
  }
  if (!end) throw ChainError(std::string(source) + ": missing 'end_effector offset X Y Z'");
  try {
    return Chain(name, std::move(joints), *end);
  } catch (const ChainError& e) {
    throw ChainError(std::string(source) + ": " + e.what());
  }
}

std::string format_chain(const Chain& chain) {
  std::ostringstream out;
  out << "# synergy chain: joints in order, offsets in metres (parent frame), limits in radians\n";
  out << "chain " << chain.name() << "\n";
  for (const Joint& j : chain.joints()) {
    out << "joint " << j.name << " role " << role_name(j.role) << " offset " << exact_number(j.offset.x()) << ' '
        << exact_number(j.offset.y()) << ' ' << exact_number(j.offset.z()) << "\n";
    for (const Dof& d : j.dofs)
      out << "  dof " << d.name << " axis " << exact_number(d.axis.x()) << ' ' << exact_number(d.axis.y()) << ' '
          << exact_number(d.axis.z()) << " limits_rad " << exact_number(d.lower) << ' ' << exact_number(d.upper) << "\n";
  }
  const auto& e = chain.end_offset();
  out << "end_effector offset " << exact_number(e.x()) << ' ' << exact_number(e.y()) << ' ' << exact_number(e.z()) << "\n";
  return out.str();
}

}  // namespace synergy
