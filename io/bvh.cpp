#include <synergy/io/bvh.hpp>

#include <charconv>
#include <cmath>
#include <cstdio>
#include <numbers>
#include <set>

#include <synergy/io/text_file.hpp>
#include <synergy/io/text_scanner.hpp>

namespace synergy::io {

std::string BvhOptions::validate() const {
  if (!std::isfinite(metres_per_unit) || metres_per_unit < 0.0)
    return "metres_per_unit must be finite and >= 0 (0 = detect), got " + std::to_string(metres_per_unit);
  if (max_depth < 1 || max_depth > 1024) return "max_depth must be in 1..1024, got " + std::to_string(max_depth);
  if (max_joints < 1 || max_joints > 1000000) return "max_joints must be in 1..1000000, got " + std::to_string(max_joints);
  return {};
}

namespace {

constexpr int kMaxChannelsPerJoint = 12;

bool parse_channel(std::string_view t, ChannelType& type) {
  static constexpr std::pair<std::string_view, ChannelType> kNames[] = {
      {"Xposition", ChannelType::Xposition}, {"Yposition", ChannelType::Yposition},
      {"Zposition", ChannelType::Zposition}, {"Xrotation", ChannelType::Xrotation},
      {"Yrotation", ChannelType::Yrotation}, {"Zrotation", ChannelType::Zrotation}};
  for (const auto& [name, value] : kNames)
    if (t == name) {
      type = value;
      return true;
    }
  return false;
}

class BvhParser {
 public:
  BvhParser(std::string_view text, const std::string& source, const BvhOptions& options)
      : s_(text, source), options_(options) {}

  Capture parse() {
    std::string_view t = s_.expect_token("HIERARCHY");
    if (t != "HIERARCHY") s_.fail("expected HIERARCHY, got " + quoted(t));
    t = s_.expect_token("ROOT");
    while (t == "ROOT") {
      parse_joint(-1, 1, false);
      t = s_.expect_token("MOTION");
    }
    if (joints_.empty()) s_.fail("expected ROOT, got " + quoted(t));
    if (t != "MOTION") s_.fail("expected ROOT or MOTION, got " + quoted(t));
    const int frames = parse_motion_header();
    Capture c{Skeleton(s_.source(), std::move(joints_), channels_, 1), SkeletonMotion{}, 1.0, {}};
    c.motion.source = s_.source();
    c.motion.rate_hz = rate_hz_;
    parse_frames(c.motion, frames);
    for (const SkeletonJoint& j : c.skeleton.joints())
      for (const Channel& ch : j.channels)
        if (is_rotation(ch.type)) c.motion.values.row(ch.index) *= std::numbers::pi / 180.0;
    if (options_.unwrap) unwrap_rotations(c.skeleton, c.motion);
    double scale = options_.metres_per_unit;
    if (scale > 0.0) {
      c.unit = "given: " + std::to_string(scale) + " m per unit";
    } else {
      std::string name;
      double extent = 0.0;
      scale = detect_length_unit(c.skeleton, &name, &extent);
      char buf[96];
      std::snprintf(buf, sizeof buf, "%s (detected: rest-pose extent %.2f m)", name.c_str(), extent);
      c.unit = buf;
    }
    scale_lengths(c, scale);
    return c;
  }

 private:
  Eigen::Vector3d parse_offset() {
    std::string_view t = s_.expect_token("OFFSET");
    if (t != "OFFSET") s_.fail("expected OFFSET, got " + quoted(t));
    Eigen::Vector3d v;
    for (int k = 0; k < 3; ++k) v[k] = s_.to_double(s_.expect_token("an OFFSET value"), "OFFSET");
    return v;
  }

  void expect_brace(char brace) {
    const std::string_view t = s_.expect_token(std::string("'") + brace + "'");
    if (t.size() != 1 || t[0] != brace) s_.fail(std::string("expected '") + brace + "', got " + quoted(t));
  }

  void add_joint(SkeletonJoint j) {
    if (static_cast<int>(joints_.size()) >= options_.max_joints)
      s_.fail("more than " + std::to_string(options_.max_joints) + " joints");
    joints_.push_back(std::move(j));
  }

  void parse_joint(int parent, int depth, bool) {
    if (depth > options_.max_depth) s_.fail("joints nested deeper than " + std::to_string(options_.max_depth));
    const long name_line = s_.line();
    std::string_view name = s_.rest_of_line();
    if (!name.empty() && name.back() == '{') s_.fail("put '{' on its own line after the joint name");
    if (name.empty()) s_.fail_at(name_line, "joint without a name");
    if (!names_.insert(std::string(name)).second) s_.fail_at(name_line, "duplicate joint name " + quoted(name));
    expect_brace('{');
    SkeletonJoint j;
    j.name = std::string(name);
    j.parent = parent;
    j.offset = parse_offset();
    std::string_view t = s_.expect_token("CHANNELS");
    if (t != "CHANNELS") s_.fail("joint " + quoted(name) + ": expected CHANNELS, got " + quoted(t));
    const auto n = static_cast<int>(
        s_.to_integer(s_.expect_token("a channel count"), "channel count", 0, kMaxChannelsPerJoint));
    for (int k = 0; k < n; ++k) {
      t = s_.expect_token("a channel name");
      ChannelType type{};
      if (!parse_channel(t, type))
        s_.fail("joint " + quoted(name) + ": unknown channel " + quoted(t) + " (declared " + std::to_string(n) +
                " channels)");
      j.channels.push_back({type, channels_++});
    }
    const int self = static_cast<int>(joints_.size());
    add_joint(std::move(j));
    for (;;) {
      t = s_.expect_token("JOINT, End Site or '}'");
      if (t == "}") return;
      if (t == "JOINT") {
        parse_joint(self, depth + 1, false);
      } else if (t == "End") {
        t = s_.expect_token("Site");
        if (t != "Site") s_.fail("expected 'End Site', got 'End " + std::string(t) + "'");
        if (depth + 1 > options_.max_depth) s_.fail("joints nested deeper than " + std::to_string(options_.max_depth));
        expect_brace('{');
        SkeletonJoint e;
        e.name = joints_[static_cast<std::size_t>(self)].name + "_EndSite";
        if (names_.count(e.name)) e.name += std::to_string(joints_.size());
        names_.insert(e.name);
        e.parent = self;
        e.end_site = true;
        e.offset = parse_offset();
        expect_brace('}');
        add_joint(std::move(e));
      } else if (t == "CHANNELS" || t == "OFFSET") {
        s_.fail("joint " + quoted(joints_[static_cast<std::size_t>(self)].name) + ": second " + std::string(t));
      } else {
        s_.fail("expected JOINT, End Site or '}', got " + quoted(t));
      }
    }
  }

  int parse_motion_header() {
    std::string_view t = s_.expect_token("Frames:");
    if (t == "Frames") {
      t = s_.expect_token("':'");
      if (t != ":") s_.fail("expected 'Frames:', got 'Frames " + std::string(t) + "'");
    } else if (t != "Frames:") {
      s_.fail("expected 'Frames:', got " + quoted(t));
    }
    const long long frames = s_.to_integer(s_.expect_token("the frame count"), "frame count", 0, 100000000);
    t = s_.expect_token("Frame Time:");
    if (t != "Frame") s_.fail("expected 'Frame Time:', got " + quoted(t));
    t = s_.expect_token("Time:");
    if (t == "Time") {
      t = s_.expect_token("':'");
      if (t != ":") s_.fail("expected 'Frame Time:'");
    } else if (t != "Time:") {
      s_.fail("expected 'Frame Time:', got 'Frame " + std::string(t) + "'");
    }
    const double dt = s_.to_double(s_.expect_token("the frame time"), "frame time");
    if (!(dt > 1e-7 && dt <= 3600.0)) s_.fail("frame time must be in (1e-7, 3600] s, got " + std::to_string(dt));
    rate_hz_ = 1.0 / dt;
    s_.rest_of_line();
    // Each value takes at least two bytes (a digit and a separator), so a header cannot make us
    // allocate more than the file could hold.
    const auto cap = channels_ > 0 ? static_cast<long long>((s_.remaining() + 1) / 2 / static_cast<std::size_t>(channels_))
                                   : 0LL;
    if (frames > cap)
      s_.fail("declares " + std::to_string(frames) + " frames but the rest of the file can hold at most " +
              std::to_string(cap));
    return static_cast<int>(frames);
  }

  void parse_frames(SkeletonMotion& motion, int frames) {
    motion.values.resize(channels_, frames);
    int f = 0;
    std::string_view line;
    while (f < frames) {
      if (!s_.next_line(line)) s_.fail("file ends after " + std::to_string(f) + " of " + std::to_string(frames) + " frames");
      if (is_blank(line)) continue;
      parse_values(line, motion.values.col(f).data(), f);
      ++f;
    }
    while (s_.next_line(line))
      if (!is_blank(line)) s_.fail("data after the " + std::to_string(frames) + " declared frames");
  }

  static bool is_blank(std::string_view line) {
    for (const char c : line)
      if (c != ' ' && c != '\t' && c != '\r' && c != '\f' && c != '\v') return false;
    return true;
  }

  static constexpr double kMaxChannelValue = 1e6;

  void parse_values(std::string_view line, double* out, int frame) {
    int count = 0;
    std::size_t i = 0;
    while (i < line.size()) {
      while (i < line.size() && (line[i] == ' ' || line[i] == '\t' || line[i] == '\r')) ++i;
      if (i >= line.size()) break;
      std::size_t e = i;
      while (e < line.size() && line[e] != ' ' && line[e] != '\t' && line[e] != '\r') ++e;
      const std::string_view tok = line.substr(i, e - i);
      if (count >= channels_)
        s_.fail("frame " + std::to_string(frame + 1) + " has more than " + std::to_string(channels_) + " values");
      const char* b = tok.data();
      if (*b == '+') ++b;
      double v = 0.0;
      const auto [ptr, ec] = std::from_chars(b, tok.data() + tok.size(), v);
      if (ec != std::errc() || ptr != tok.data() + tok.size() || b == tok.data() + tok.size())
        s_.fail("frame " + std::to_string(frame + 1) + ", value " + std::to_string(count + 1) + ": not a number: " +
                quoted(tok));
      if (!std::isfinite(v))
        s_.fail("frame " + std::to_string(frame + 1) + ", value " + std::to_string(count + 1) + ": non-finite " +
                quoted(tok));
      // Finite is not enough: a rotation of 1e308 degrees has no meaningful sine, and nothing a
      // capture measures is a million units (a kilometre in millimetres, 2,778 turns) or more.
      if (std::abs(v) > kMaxChannelValue)
        s_.fail("frame " + std::to_string(frame + 1) + ", value " + std::to_string(count + 1) + ": " + quoted(tok) +
                " is out of range (|value| <= 1e6)");
      out[count++] = v;
      i = e;
    }
    if (count != channels_)
      s_.fail("frame " + std::to_string(frame + 1) + " has " + std::to_string(count) + " values, expected " +
              std::to_string(channels_) + " (one per channel)");
  }

  TextScanner s_;
  const BvhOptions& options_;
  std::vector<SkeletonJoint> joints_;
  std::set<std::string> names_;
  int channels_ = 0;
  double rate_hz_ = 0.0;
};

}  // namespace

Capture parse_bvh(std::string_view text, const std::string& source, const BvhOptions& options) {
  if (const std::string e = options.validate(); !e.empty()) throw IoError(where(source, 0, "BVH options: " + e));
  if (text.size() > options.max_bytes) throw IoError(where(source, 0, "larger than max_bytes"));
  return BvhParser(text, source, options).parse();
}

Capture read_bvh(const std::string& path, const BvhOptions& options) {
  const std::string text = read_text_file(path, options.max_bytes);
  return parse_bvh(text, path, options);
}

}  // namespace synergy::io
