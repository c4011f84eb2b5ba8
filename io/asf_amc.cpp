#include <synergy/io/asf_amc.hpp>

#include <cctype>
#include <charconv>
#include <cmath>
#include <cstdio>
#include <map>
#include <numbers>

#include <synergy/io/text_file.hpp>
#include <synergy/io/text_scanner.hpp>

namespace synergy::io {

std::string AsfOptions::validate() const {
  if (!std::isfinite(metres_per_unit) || metres_per_unit < 0.0)
    return "metres_per_unit must be finite and >= 0 (0 = from :units), got " + std::to_string(metres_per_unit);
  if (max_bones < 1 || max_bones > 100000) return "max_bones must be in 1..100000";
  if (max_depth < 1 || max_depth > 1024) return "max_depth must be in 1..1024";
  return {};
}

std::string AmcOptions::validate() const {
  if (!std::isfinite(rate_hz) || rate_hz < 0.0 || rate_hz > 1e6)
    return "rate_hz must be in [0, 1e6] (0 = from the file name), got " + std::to_string(rate_hz);
  return {};
}

namespace {

constexpr int kMaxWords = 16;

struct Words {
  std::string_view w[kMaxWords];
  int n = 0;
  std::string_view operator[](int i) const { return w[i]; }
};

Words words_of(std::string_view line) {
  Words out;
  split_words(line, out.w, kMaxWords, out.n);
  return out;
}

std::string lower(std::string_view s) {
  std::string out(s);
  for (char& c : out) c = static_cast<char>(std::tolower(static_cast<unsigned char>(c)));
  return out;
}

/// "XYZ" order → C = R_last·…·R_first (first letter applied first).
Eigen::Matrix3d euler(const Eigen::Vector3d& angles_rad, std::string_view order, const TextScanner& s) {
  if (order.size() != 3) s.fail("rotation order must be three of X, Y, Z, got " + quoted(order));
  Eigen::Matrix3d r = Eigen::Matrix3d::Identity();
  bool seen[3] = {false, false, false};
  for (const char c : order) {
    const int a = std::toupper(static_cast<unsigned char>(c)) - 'X';
    if (a < 0 || a > 2 || seen[a]) s.fail("rotation order must be a permutation of XYZ, got " + quoted(order));
    seen[a] = true;
    r = axis_rotation(a, angles_rad[a]) * r;
  }
  return r;
}

struct Bone {
  std::string name;
  long line = 0;
  Eigen::Vector3d direction = Eigen::Vector3d::Zero();
  double length = 0.0;
  Eigen::Vector3d axis_deg = Eigen::Vector3d::Zero();
  std::string axis_order = "XYZ";
  std::vector<ChannelType> dofs;  // in AMC value order
  int parent = -1;                // bone index, −1 = root
  std::vector<int> children;
};

bool dof_type(std::string_view t, ChannelType& type, bool root) {
  const std::string l = lower(t);
  if (l == "rx") type = ChannelType::Xrotation;
  else if (l == "ry") type = ChannelType::Yrotation;
  else if (l == "rz") type = ChannelType::Zrotation;
  else if (root && l == "tx") type = ChannelType::Xposition;
  else if (root && l == "ty") type = ChannelType::Yposition;
  else if (root && l == "tz") type = ChannelType::Zposition;
  else return false;
  return true;
}

class AsfParser {
 public:
  AsfParser(std::string_view text, const std::string& source, const AsfOptions& o) : s_(text, source), o_(o) {}

  AsfSkeleton parse() {
    std::string_view line;
    bool have_line = next(line);
    bool saw_bonedata = false, saw_hierarchy = false;
    while (have_line) {
      const Words w = words_of(line);
      const std::string key = lower(w[0]);
      if (key == ":units") {
        have_line = parse_units(line);
      } else if (key == ":root") {
        have_line = parse_root(line);
      } else if (key == ":bonedata") {
        saw_bonedata = true;
        have_line = parse_bonedata(line);
      } else if (key == ":hierarchy") {
        saw_hierarchy = true;
        have_line = parse_hierarchy(line);
      } else if (key == ":version" || key == ":name" || key == ":documentation" || key == ":skin") {
        do have_line = next(line);
        while (have_line && line_key(line)[0] != ':');
      } else if (!key.empty() && key[0] == ':') {
        s_.fail("unknown ASF section " + quoted(w[0]));
      } else {
        s_.fail("expected an ASF section keyword (':units', ':root', ':bonedata', ':hierarchy'), got " + quoted(w[0]));
      }
    }
    if (!saw_bonedata) s_.fail("no :bonedata section");
    if (!saw_hierarchy) s_.fail("no :hierarchy section");
    return build();
  }

 private:
  // Next non-blank, non-comment line.
  bool next(std::string_view& line) {
    while (s_.next_line(line)) {
      const Words w = words_of(line);
      if (w.n == 0 || w[0][0] == '#') continue;
      return true;
    }
    return false;
  }
  static std::string line_key(std::string_view line) {
    const Words w = words_of(line);
    return w.n ? std::string(w[0]) : std::string(" ");
  }
  double num(std::string_view t, std::string_view what) const { return s_.to_double(t, what); }

  bool parse_units(std::string_view& line) {
    while (next(line)) {
      const Words w = words_of(line);
      if (w[0][0] == ':') return true;
      const std::string k = lower(w[0]);
      if (w.n != 2) s_.fail(":units: expected 'name value', got " + quoted(line));
      if (k == "length") {
        length_unit_ = num(w[1], "units length");
        if (!(length_unit_ > 1e-9 && length_unit_ < 1e9)) s_.fail(":units length must be > 0, got " + quoted(w[1]));
      } else if (k == "angle") {
        const std::string a = lower(w[1]);
        if (a == "deg" || a == "degree" || a == "degrees") degrees_ = true;
        else if (a == "rad" || a == "radian" || a == "radians") degrees_ = false;
        else s_.fail(":units angle must be deg or rad, got " + quoted(w[1]));
      } else if (k != "mass") {
        s_.fail(":units: unknown entry " + quoted(w[0]));
      }
    }
    return false;
  }

  double angle(std::string_view t, std::string_view what) const {
    const double v = num(t, what);
    return degrees_ ? v * std::numbers::pi / 180.0 : v;
  }

  bool parse_root(std::string_view& line) {
    while (next(line)) {
      const Words w = words_of(line);
      if (w[0][0] == ':') return true;
      const std::string k = lower(w[0]);
      if (k == "order") {
        if (w.n < 2 || w.n > 7) s_.fail(":root order: expected 1 to 6 of TX TY TZ RX RY RZ");
        root_dofs_.clear();
        for (int i = 1; i < w.n; ++i) {
          ChannelType t{};
          if (!dof_type(w[i], t, true)) s_.fail(":root order: unknown " + quoted(w[i]));
          for (const ChannelType u : root_dofs_)
            if (u == t) s_.fail(":root order: " + quoted(w[i]) + " appears twice");
          root_dofs_.push_back(t);
        }
      } else if (k == "axis") {
        if (w.n != 2) s_.fail(":root axis: expected one order such as XYZ");
        root_axis_ = std::string(w[1]);
        euler(Eigen::Vector3d::Zero(), root_axis_, s_);
      } else if (k == "position" || k == "orientation") {
        if (w.n != 4) s_.fail(":root " + k + ": expected 3 values, got " + std::to_string(w.n - 1));
        Eigen::Vector3d v;
        for (int i = 0; i < 3; ++i) v[i] = num(w[i + 1], ":root " + k);
        (k == "position" ? root_position_ : root_orientation_) = v;
      } else {
        s_.fail(":root: unknown entry " + quoted(w[0]));
      }
    }
    return false;
  }

  bool parse_bonedata(std::string_view& line) {
    bool more = next(line);
    while (more) {
      Words w = words_of(line);
      if (w[0][0] == ':') return true;
      if (lower(w[0]) != "begin") s_.fail(":bonedata: expected 'begin', got " + quoted(w[0]));
      if (static_cast<int>(bones_.size()) >= o_.max_bones) s_.fail("more than " + std::to_string(o_.max_bones) + " bones");
      Bone b;
      b.line = s_.line();
      bool limits = false, have_dir = false, have_len = false;
      for (;;) {
        if (!next(line)) s_.fail("file ends inside a bone (missing 'end')");
        w = words_of(line);
        const std::string k = lower(w[0]);
        if (k == "end") break;
        if (k == "begin" || k[0] == ':') s_.fail("bone " + quoted(b.name) + ": missing 'end'");
        if (k == "id") {
          limits = false;
        } else if (k == "name") {
          if (w.n != 2) s_.fail("bone name: expected one word");
          b.name = std::string(w[1]);
          limits = false;
        } else if (k == "direction") {
          if (w.n != 4) s_.fail("bone " + quoted(b.name) + " direction: expected 3 values");
          for (int i = 0; i < 3; ++i) b.direction[i] = num(w[i + 1], "direction");
          have_dir = true;
          limits = false;
        } else if (k == "length") {
          if (w.n != 2) s_.fail("bone " + quoted(b.name) + " length: expected 1 value");
          b.length = num(w[1], "length");
          if (b.length < 0.0 || b.length > 1e6) s_.fail("bone " + quoted(b.name) + ": length out of range " + quoted(w[1]));
          have_len = true;
          limits = false;
        } else if (k == "axis") {
          if (w.n != 5) s_.fail("bone " + quoted(b.name) + " axis: expected 3 angles and an order");
          for (int i = 0; i < 3; ++i) b.axis_deg[i] = num(w[i + 1], "axis");
          b.axis_order = std::string(w[4]);
          euler(Eigen::Vector3d::Zero(), b.axis_order, s_);
          limits = false;
        } else if (k == "dof") {
          if (w.n < 2 || w.n > 4) s_.fail("bone " + quoted(b.name) + " dof: expected 1 to 3 of rx ry rz");
          for (int i = 1; i < w.n; ++i) {
            ChannelType t{};
            if (!dof_type(w[i], t, false))
              s_.fail("bone " + quoted(b.name) + ": unsupported dof " + quoted(w[i]) + " (rx, ry, rz only)");
            for (const ChannelType u : b.dofs)
              if (u == t) s_.fail("bone " + quoted(b.name) + ": dof " + quoted(w[i]) + " appears twice");
            b.dofs.push_back(t);
          }
          limits = false;
        } else if (k == "limits" || (limits && !k.empty() && k[0] == '(')) {
          limits = true;  // limits are not needed to evaluate poses; the syntax is not checked further
        } else if (k == "bodymass" || k == "cofmass") {
          limits = false;
        } else {
          s_.fail("bone " + quoted(b.name) + ": unknown entry " + quoted(w[0]));
        }
      }
      if (b.name.empty()) s_.fail_at(b.line, "bone without a name");
      if (!have_dir || !have_len) s_.fail_at(b.line, "bone " + quoted(b.name) + " lacks direction or length");
      const double dn = b.direction.norm();
      if (dn > 0.0) b.direction /= dn;
      if (lower(b.name) == "root" || index_.count(b.name)) s_.fail_at(b.line, "duplicate bone name " + quoted(b.name));
      index_[b.name] = static_cast<int>(bones_.size());
      bones_.push_back(std::move(b));
      more = next(line);
    }
    return false;
  }

  bool parse_hierarchy(std::string_view& line) {
    if (!next(line)) s_.fail(":hierarchy: expected 'begin'");
    Words w = words_of(line);
    if (lower(w[0]) != "begin") s_.fail(":hierarchy: expected 'begin', got " + quoted(w[0]));
    for (;;) {
      if (!next(line)) s_.fail(":hierarchy: file ends before 'end'");
      w = words_of(line);
      if (lower(w[0]) == "end") break;
      if (w.n > kMaxWords) s_.fail(":hierarchy: more than " + std::to_string(kMaxWords - 1) + " children on one line");
      const int parent = bone_index(w[0], true);
      for (int i = 1; i < w.n; ++i) {
        const int child = bone_index(w[i], false);
        Bone& c = bones_[static_cast<std::size_t>(child)];
        if (attached_[static_cast<std::size_t>(child)])
          s_.fail(":hierarchy: bone " + quoted(w[i]) + " has two parents");
        attached_[static_cast<std::size_t>(child)] = true;
        c.parent = parent;
        if (parent >= 0) bones_[static_cast<std::size_t>(parent)].children.push_back(child);
        else root_children_.push_back(child);
      }
    }
    return next(line);
  }

  int bone_index(std::string_view name, bool allow_root) {
    if (attached_.size() != bones_.size()) attached_.assign(bones_.size(), false);
    if (allow_root && lower(name) == "root") return -1;
    const auto it = index_.find(std::string(name));
    if (it == index_.end()) s_.fail(":hierarchy: unknown bone " + quoted(name));
    return it->second;
  }

  AsfSkeleton build() {
    AsfSkeleton out;
    out.degrees = degrees_;
    out.metres_per_unit = o_.metres_per_unit > 0.0 ? o_.metres_per_unit : 0.0254 / length_unit_;
    char buf[128];
    if (o_.metres_per_unit > 0.0) std::snprintf(buf, sizeof buf, "given (%.9g m per unit)", out.metres_per_unit);
    else std::snprintf(buf, sizeof buf, ":units length %g (%.9g m per unit)", length_unit_, out.metres_per_unit);
    out.unit = buf;
    const double m = out.metres_per_unit;
    std::vector<SkeletonJoint> joints;
    int column = 0;
    // Root: translation channels replace its position; rotations in `order`, first applied first.
    SkeletonJoint root;
    root.name = "root";
    root.offset = root_position_ * m;
    const Eigen::Vector3d orient = degrees_ ? Eigen::Vector3d(root_orientation_ * std::numbers::pi / 180.0) : root_orientation_;
    root.pre_rotation = euler(orient, root_axis_, s_);
    AmcBone amc_root{"root", column, static_cast<int>(root_dofs_.size())};
    std::vector<Channel> rot;
    for (std::size_t i = 0; i < root_dofs_.size(); ++i) {
      const Channel c{root_dofs_[i], column++};
      if (is_rotation(c.type)) rot.insert(rot.begin(), c);
      else root.channels.push_back(c);
    }
    root.channels.insert(root.channels.end(), rot.begin(), rot.end());
    joints.push_back(root);
    out.amc_bones.push_back(amc_root);
    // Breadth-first from the root so parents precede children; depth capped.
    struct Item { int bone; int parent_joint; int depth; };
    std::vector<Item> queue;
    for (const int c : root_children_) queue.push_back({c, 0, 1});
    std::vector<int> joint_of_bone(bones_.size(), -1);
    for (std::size_t q = 0; q < queue.size(); ++q) {
      const Item it = queue[q];
      const Bone& b = bones_[static_cast<std::size_t>(it.bone)];
      if (it.depth > o_.max_depth) s_.fail_at(b.line, "bones nested deeper than " + std::to_string(o_.max_depth));
      if (joint_of_bone[static_cast<std::size_t>(it.bone)] >= 0) s_.fail_at(b.line, "bone " + quoted(b.name) + " appears twice in the hierarchy");
      SkeletonJoint j;
      j.name = b.name;
      j.parent = it.parent_joint;
      j.offset = b.parent >= 0 ? Eigen::Vector3d(bones_[static_cast<std::size_t>(b.parent)].direction *
                                                 bones_[static_cast<std::size_t>(b.parent)].length * m)
                               : Eigen::Vector3d::Zero();
      j.pre_rotation = euler(b.axis_deg * (degrees_ ? std::numbers::pi / 180.0 : 1.0), b.axis_order, s_);
      if (!b.dofs.empty()) out.amc_bones.push_back({b.name, column, static_cast<int>(b.dofs.size())});
      for (const ChannelType t : b.dofs) j.channels.insert(j.channels.begin(), Channel{t, column++});
      const int self = static_cast<int>(joints.size());
      joint_of_bone[static_cast<std::size_t>(it.bone)] = self;
      joints.push_back(std::move(j));
      for (const int c : b.children) queue.push_back({c, self, it.depth + 1});
      if (b.children.empty()) {
        SkeletonJoint e;
        e.name = b.name + "_end";
        e.parent = self;
        e.end_site = true;
        e.offset = b.direction * b.length * m;
        joints.push_back(std::move(e));
      }
      if (queue.size() > 4 * bones_.size() + 8) s_.fail(":hierarchy: cycle");
    }
    for (std::size_t i = 0; i < bones_.size(); ++i)
      if (joint_of_bone[i] < 0) s_.fail_at(bones_[i].line, "bone " + quoted(bones_[i].name) + " is not connected to the root");
    out.skeleton = Skeleton(s_.source(), std::move(joints), column, 1);
    return out;
  }

  TextScanner s_;
  const AsfOptions& o_;
  double length_unit_ = 1.0;
  bool degrees_ = true;
  std::vector<ChannelType> root_dofs_{ChannelType::Xposition, ChannelType::Yposition, ChannelType::Zposition,
                                      ChannelType::Xrotation, ChannelType::Yrotation, ChannelType::Zrotation};
  std::string root_axis_ = "XYZ";
  Eigen::Vector3d root_position_ = Eigen::Vector3d::Zero(), root_orientation_ = Eigen::Vector3d::Zero();
  std::vector<Bone> bones_;
  std::map<std::string, int> index_;
  std::vector<bool> attached_;
  std::vector<int> root_children_;
};

double rate_from_name(const std::string& path) {
  std::string stem = path;
  if (const auto slash = stem.find_last_of('/'); slash != std::string::npos) stem = stem.substr(slash + 1);
  if (const auto dot = stem.rfind('.'); dot != std::string::npos) stem = stem.substr(0, dot);
  const auto us = stem.rfind('_');
  if (us == std::string::npos || us + 1 >= stem.size()) return 0.0;
  int rate = 0;
  const char* b = stem.data() + us + 1;
  const char* e = stem.data() + stem.size();
  const auto [p, ec] = std::from_chars(b, e, rate);
  return (ec == std::errc() && p == e && rate >= 1 && rate <= 10000) ? rate : 0.0;
}

}  // namespace

AsfSkeleton parse_asf(std::string_view text, const std::string& source, const AsfOptions& options) {
  if (const std::string e = options.validate(); !e.empty()) throw IoError(where(source, 0, "ASF options: " + e));
  return AsfParser(text, source, options).parse();
}

AsfSkeleton read_asf(const std::string& path, const AsfOptions& options) {
  return parse_asf(read_text_file(path, options.max_bytes), path, options);
}

Capture parse_amc(std::string_view text, const std::string& source, const AsfSkeleton& asf, const AmcOptions& options) {
  if (const std::string e = options.validate(); !e.empty()) throw IoError(where(source, 0, "AMC options: " + e));
  TextScanner s(text, source);
  std::map<std::string, int, std::less<>> bone_of;
  for (std::size_t i = 0; i < asf.amc_bones.size(); ++i) bone_of[asf.amc_bones[i].name] = static_cast<int>(i);
  const int columns = asf.skeleton.channel_count();
  bool degrees = asf.degrees;
  std::vector<double> data;
  std::vector<int> seen(asf.amc_bones.size(), -1);
  std::vector<double> frame(static_cast<std::size_t>(columns), 0.0);
  long long expected_number = -1;
  int frames = 0;
  long frame_line = 0;
  const auto finish_frame = [&]() {
    for (std::size_t b = 0; b < asf.amc_bones.size(); ++b)
      if (asf.amc_bones[b].count > 0 && seen[b] != frames)
        s.fail_at(frame_line, "frame " + std::to_string(expected_number - 1) + " lacks bone " + quoted(asf.amc_bones[b].name));
    data.insert(data.end(), frame.begin(), frame.end());
    ++frames;
  };
  std::string_view line;
  bool in_frame = false;
  while (s.next_line(line)) {
    Words w = words_of(line);
    if (w.n == 0 || w[0][0] == '#') continue;
    if (w[0][0] == ':') {
      if (in_frame) s.fail("header keyword " + quoted(w[0]) + " after the first frame");
      const std::string k = lower(w[0]);
      if (k == ":degrees") degrees = true;
      else if (k == ":radians") degrees = false;
      else if (k != ":fully-specified") s.fail("unknown AMC keyword " + quoted(w[0]));
      continue;
    }
    if (w.n == 1 && std::isdigit(static_cast<unsigned char>(w[0][0]))) {
      const long long number = s.to_integer(w[0], "frame number", 0, 1000000000);
      if (in_frame) finish_frame();
      else if (number != 1 && number != 0) s.fail("first frame is numbered " + std::to_string(number) + ", expected 1");
      if (in_frame && number != expected_number)
        s.fail("frame number " + std::to_string(number) + ", expected " + std::to_string(expected_number));
      expected_number = number + 1;
      in_frame = true;
      frame_line = s.line();
      // Each frame needs at least its number and a bone name: the file size caps the frame count.
      if (static_cast<std::size_t>(frames) * 4 > text.size()) s.fail("too many frames for the file size");
      continue;
    }
    if (!in_frame) s.fail("bone line " + quoted(w[0]) + " before the first frame number");
    const auto it = bone_of.find(w[0]);
    if (it == bone_of.end()) s.fail("unknown bone " + quoted(w[0]) + " (not in the ASF or without dofs)");
    const AmcBone& b = asf.amc_bones[static_cast<std::size_t>(it->second)];
    if (seen[static_cast<std::size_t>(it->second)] == frames) s.fail("bone " + quoted(w[0]) + " given twice in one frame");
    seen[static_cast<std::size_t>(it->second)] = frames;
    if (w.n - 1 != b.count)
      s.fail("bone " + quoted(w[0]) + " has " + std::to_string(w.n - 1) + " values, expected " + std::to_string(b.count));
    for (int i = 0; i < b.count; ++i)
      frame[static_cast<std::size_t>(b.first_column + i)] = s.to_double(w[i + 1], "value of " + b.name);
  }
  if (!in_frame) s.fail("no frames");
  finish_frame();

  Capture c{asf.skeleton, SkeletonMotion{}, asf.metres_per_unit, asf.unit};
  c.motion.source = source;
  c.motion.rate_hz = options.rate_hz > 0.0 ? options.rate_hz : rate_from_name(source);
  if (c.motion.rate_hz <= 0.0) c.motion.rate_hz = 120.0;
  c.motion.values = Eigen::Map<const Eigen::MatrixXd>(data.data(), columns, frames);
  const double to_rad = degrees ? std::numbers::pi / 180.0 : 1.0;
  for (const SkeletonJoint& j : c.skeleton.joints())
    for (const Channel& ch : j.channels)
      c.motion.values.row(ch.index) *= is_rotation(ch.type) ? to_rad : asf.metres_per_unit;
  if (options.unwrap) unwrap_rotations(c.skeleton, c.motion);
  return c;
}

Capture read_amc(const std::string& path, const AsfSkeleton& asf, const AmcOptions& options) {
  return parse_amc(read_text_file(path, options.max_bytes), path, asf, options);
}

}  // namespace synergy::io
