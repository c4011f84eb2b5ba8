#include <synergy/io/hugmp.hpp>

#include <algorithm>
#include <charconv>
#include <cmath>
#include <filesystem>
#include <map>
#include <numbers>
#include <set>
#include <stdexcept>
#include <tuple>

#include <synergy/core/errors.hpp>
#include <synergy/core/kinematics.hpp>
#include <synergy/io/text_file.hpp>
#include <synergy/io/text_scanner.hpp>

namespace synergy::io {
namespace {

constexpr double kDeg = std::numbers::pi / 180.0;
constexpr int kFields = 10;
constexpr const char* kHeader[kFields] = {"task",
                                          "repetition",
                                          "motion_id",
                                          "from",
                                          "to",
                                          "sample",
                                          "q1_sh_abd_add_deg",
                                          "q2_sh_flex_ext_deg",
                                          "q3_sh_int_ext_rot_deg",
                                          "q4_elbow_flex_ext_deg"};
constexpr const char* kDofNames[4] = {"q1_sh_abd_add", "q2_sh_flex_ext", "q3_sh_int_ext_rot", "q4_elbow_flex_ext"};

std::string_view trim(std::string_view s) {
  while (!s.empty() && (s.front() == ' ' || s.front() == '\t' || s.front() == '\r')) s.remove_prefix(1);
  while (!s.empty() && (s.back() == ' ' || s.back() == '\t' || s.back() == '\r')) s.remove_suffix(1);
  return s;
}

/// Splits a CSV line (no quoting in these files) into at most `max` fields; returns the count,
/// or max + 1 when there are more.
int split_csv(std::string_view line, std::string_view* out, int max) {
  int n = 0;
  std::size_t start = 0;
  while (true) {
    const std::size_t comma = line.find(',', start);
    if (n == max) return max + 1;
    out[n++] = trim(line.substr(start, comma == std::string_view::npos ? std::string_view::npos : comma - start));
    if (comma == std::string_view::npos) return n;
    start = comma + 1;
  }
}

bool valid_code(std::string_view code) {
  if (code == "R" || code == "K" || code == "M" || code == "S") return true;
  if (code.empty() || code.size() > 2) return false;
  int v = 0;
  const auto [p, ec] = std::from_chars(code.data(), code.data() + code.size(), v);
  return ec == std::errc() && p == code.data() + code.size() && v >= 1 && v <= 12;
}

bool is_digit_code(std::string_view c) { return !c.empty() && c.front() >= '0' && c.front() <= '9'; }

std::string subject_from_path(const std::string& source) {
  const std::string stem = std::filesystem::path(source).filename().string();
  std::size_t n = 0;
  if (!stem.empty() && (stem[0] == 'S' || stem[0] == 's')) {
    n = 1;
    while (n < stem.size() && stem[n] >= '0' && stem[n] <= '9') ++n;
  }
  return n > 1 ? "S" + stem.substr(1, n - 1) : "unknown";
}

void fill_positions(const Chain& chain, KinematicsWorkspace& ws, Motion& m) {
  VectorQ q(4);
  for (int f = 0; f < m.frames(); ++f) {
    for (int k = 0; k < 4; ++k) q[k] = m.angles(k, f);
    forward_kinematics(chain, ws, q);
    m.point(f, 0) = ws.point(0);
    m.point(f, 1) = ws.point(1);
    m.point(f, 2) = ws.point(2);
  }
}

}  // namespace

std::string HugmpArm::validate() const {
  const auto bad = [](const char* field, double v, const char* why) {
    return std::string(field) + ": " + std::to_string(v) + ": " + why;
  };
  if (!std::isfinite(upper_arm) || upper_arm <= 0.05 || upper_arm > 1.0)
    return bad("upper_arm", upper_arm, "must be in (0.05, 1] m");
  if (!std::isfinite(forearm_hand) || forearm_hand <= 0.05 || forearm_hand > 1.5)
    return bad("forearm_hand", forearm_hand, "must be in (0.05, 1.5] m");
  if (!shoulder.allFinite() || shoulder.norm() > 10.0) return "shoulder: must be finite and within 10 m of the origin";
  return {};
}

Chain hugmp_chain(const HugmpArm& arm) {
  if (const std::string e = arm.validate(); !e.empty()) throw ChainError("hugmp arm: " + e);
  // Limits are generous (the exoskeleton's readings, not anatomy): FK of the data never clamps.
  const auto dof = [](const char* name, Eigen::Vector3d axis, double lo, double hi) {
    return Dof{name, axis, lo * kDeg, hi * kDeg};
  };
  std::vector<Joint> joints;
  joints.push_back({"shoulder", Role::Shoulder, arm.shoulder,
                    {dof(kDofNames[0], Eigen::Vector3d::UnitX(), -180, 180),
                     dof(kDofNames[1], Eigen::Vector3d::UnitY(), -180, 180),
                     dof(kDofNames[2], -Eigen::Vector3d::UnitZ(), -180, 180)}});
  joints.push_back({"elbow", Role::Elbow, Eigen::Vector3d(0, 0, -arm.upper_arm),
                    {dof(kDofNames[3], -Eigen::Vector3d::UnitY(), -30, 180)}});
  return Chain("hugmp_right_arm", std::move(joints), Eigen::Vector3d(0, 0, -arm.forearm_hand));
}

std::string hugmp_kind_from_codes(std::string_view from, std::string_view to) {
  if (from == "R" && is_digit_code(to)) return "reach";
  if (is_digit_code(from) && to == "R") return "return";
  if (is_digit_code(from) && is_digit_code(to)) return "target_to_target";
  return "other";
}

std::vector<HugmpMotionInfo> parse_hugmp_motions(std::string_view text, const std::string& source) {
  TextScanner sc(text, source);
  std::string_view line;
  std::string_view f[7];
  if (!sc.next_line(line)) sc.fail_at(1, "empty file, expected header motion_id,task,motion_in_task,from,to,kind");
  const char* header[6] = {"motion_id", "task", "motion_in_task", "from", "to", "kind"};
  if (split_csv(line, f, 6) != 6 || !std::equal(f, f + 6, header))
    sc.fail("bad header '" + quoted(line) + "', expected motion_id,task,motion_in_task,from,to,kind");
  std::vector<HugmpMotionInfo> table;
  std::set<int> seen;
  while (sc.next_line(line)) {
    if (trim(line).empty()) continue;
    if (split_csv(line, f, 6) != 6) sc.fail("expected 6 comma-separated fields");
    HugmpMotionInfo m;
    m.motion_id = static_cast<int>(sc.to_integer(f[0], "motion_id", 1, 10000));
    m.task = static_cast<int>(sc.to_integer(f[1], "task", 1, 1000));
    m.motion_in_task = static_cast<int>(sc.to_integer(f[2], "motion_in_task", 1, 10000));
    if (!valid_code(f[3])) sc.fail("from: bad posture code '" + quoted(f[3]) + "'");
    if (!valid_code(f[4])) sc.fail("to: bad posture code '" + quoted(f[4]) + "'");
    if (f[5].empty() || f[5].size() > 64) sc.fail("kind: empty or too long");
    m.from = f[3];
    m.to = f[4];
    m.kind = f[5];
    if (!seen.insert(m.motion_id).second) sc.fail("motion_id " + std::to_string(m.motion_id) + " listed twice");
    table.push_back(std::move(m));
  }
  if (table.empty()) sc.fail("no motions listed");
  return table;
}

std::vector<HugmpMotionInfo> read_hugmp_motions(const std::string& path) {
  return parse_hugmp_motions(read_text_file(path, std::size_t{1} << 20), path);
}

const HugmpMotionInfo* find_motion_info(const std::vector<HugmpMotionInfo>& table, int motion_id) {
  for (const auto& m : table)
    if (m.motion_id == motion_id) return &m;
  return nullptr;
}

std::string HugmpOptions::validate() const {
  if (const std::string e = arm.validate(); !e.empty()) return "arm." + e;
  if (!std::isfinite(rate_hz) || rate_hz <= 0.0 || rate_hz > 1e5)
    return "rate_hz: " + std::to_string(rate_hz) + ": must be in (0, 1e5]";
  if (max_samples_per_motion < 2) return "max_samples_per_motion: " + std::to_string(max_samples_per_motion) + ": must be ≥ 2";
  if (max_motions < 1) return "max_motions: " + std::to_string(max_motions) + ": must be ≥ 1";
  if (!(max_abs_angle_deg > 0.0) || !std::isfinite(max_abs_angle_deg))
    return "max_abs_angle_deg: " + std::to_string(max_abs_angle_deg) + ": must be finite and > 0";
  return {};
}

std::string hugmp_motion_name(std::string_view subject, int task, int repetition, int motion_id) {
  char buf[64];
  std::snprintf(buf, sizeof buf, "_t%d_r%02d_m%02d", task, repetition, motion_id);
  return std::string(subject) + buf;
}

std::vector<Motion> parse_hugmp_csv(std::string_view text, const std::string& source, const HugmpOptions& options) {
  if (const std::string e = options.validate(); !e.empty()) throw IoError(where(source, 0, "options: " + e));
  const Chain chain = hugmp_chain(options.arm);
  KinematicsWorkspace ws(chain);
  const std::string subject = options.subject.empty() ? subject_from_path(source) : options.subject;

  TextScanner sc(text, source);
  std::string_view line;
  std::string_view f[kFields + 1];
  if (!sc.next_line(line)) sc.fail_at(1, "empty file, expected the HuG-MP header");
  if (split_csv(line, f, kFields) != kFields || !std::equal(f, f + kFields, kHeader)) {
    std::string expected;
    for (const char* h : kHeader) expected += (expected.empty() ? "" : ",") + std::string(h);
    sc.fail("bad header '" + quoted(line) + "', expected " + expected);
  }

  struct Building {
    int task, rep, id;
    std::string from, to;
    long first_line;
    std::vector<double> q;  // 4 per sample, degrees
  };
  std::vector<Motion> motions;
  std::set<std::tuple<int, int, int>> seen;
  std::optional<Building> cur;
  const auto finish = [&]() {
    if (!cur) return;
    const int n = static_cast<int>(cur->q.size() / 4);
    if (n < 2) sc.fail_at(cur->first_line, "motion " + std::to_string(cur->id) + " has only one sample");
    Motion m;
    m.name = hugmp_motion_name(subject, cur->task, cur->rep, cur->id);
    m.rate_hz = options.rate_hz;
    m.resize(n, {Role::Shoulder, Role::Elbow, Role::EndEffector});
    m.angles.resize(4, n);
    for (int s = 0; s < n; ++s)
      for (int k = 0; k < 4; ++k) m.angles(k, s) = cur->q[static_cast<std::size_t>(4 * s + k)] * kDeg;
    m.dof_names.assign(std::begin(kDofNames), std::end(kDofNames));
    fill_positions(chain, ws, m);
    std::string kind = hugmp_kind_from_codes(cur->from, cur->to);
    if (!options.table.empty()) kind = find_motion_info(options.table, cur->id)->kind;
    m.tags = {{"source", source},
              {"dataset", "HuG-MP"},
              {"subject", subject},
              {"task", std::to_string(cur->task)},
              {"repetition", std::to_string(cur->rep)},
              {"motion_id", std::to_string(cur->id)},
              {"from", cur->from},
              {"to", cur->to},
              {"kind", kind},
              {"segmented", "true"},
              {"first_line", std::to_string(cur->first_line)}};
    motions.push_back(std::move(m));
    cur.reset();
  };

  while (sc.next_line(line)) {
    if (trim(line).empty()) continue;
    const int n = split_csv(line, f, kFields);
    if (n != kFields)
      sc.fail("expected " + std::to_string(kFields) + " comma-separated fields, got " +
              (n > kFields ? "more" : std::to_string(n)));
    const int task = static_cast<int>(sc.to_integer(f[0], "task", 1, 1000));
    const int rep = static_cast<int>(sc.to_integer(f[1], "repetition", 1, 1000));
    const int id = static_cast<int>(sc.to_integer(f[2], "motion_id", 1, 10000));
    if (!valid_code(f[3])) sc.fail("from: bad posture code '" + quoted(f[3]) + "'");
    if (!valid_code(f[4])) sc.fail("to: bad posture code '" + quoted(f[4]) + "'");
    const long long sample = sc.to_integer(f[5], "sample", 0, options.max_samples_per_motion - 1);
    double q[4];
    for (int k = 0; k < 4; ++k) {
      q[k] = sc.to_double(f[6 + k], kHeader[6 + k]);
      if (std::abs(q[k]) > options.max_abs_angle_deg)
        sc.fail(std::string(kHeader[6 + k]) + ": " + quoted(f[6 + k]) + " exceeds ±" +
                std::to_string(options.max_abs_angle_deg) + " degrees");
    }
    const bool same = cur && cur->task == task && cur->rep == rep && cur->id == id;
    if (!same) {
      finish();
      if (!seen.insert({task, rep, id}).second)
        sc.fail("motion (task " + std::to_string(task) + ", repetition " + std::to_string(rep) + ", motion_id " +
                std::to_string(id) + ") appears twice (rows must be grouped by motion)");
      if (static_cast<int>(seen.size()) > options.max_motions)
        sc.fail("more than " + std::to_string(options.max_motions) + " motions");
      if (sample != 0) sc.fail("sample " + std::to_string(sample) + ": a motion must start at sample 0");
      if (!options.table.empty()) {
        const HugmpMotionInfo* info = find_motion_info(options.table, id);
        if (!info) sc.fail("motion_id " + std::to_string(id) + " is not in the motions table");
        if (info->task != task)
          sc.fail("motion_id " + std::to_string(id) + ": task " + std::to_string(task) + ", the table says " +
                  std::to_string(info->task));
        if (info->from != f[3] || info->to != f[4])
          sc.fail("motion_id " + std::to_string(id) + ": from/to " + std::string(f[3]) + "->" + std::string(f[4]) +
                  ", the table says " + info->from + "->" + info->to);
      }
      cur = Building{task, rep, id, std::string(f[3]), std::string(f[4]), sc.line(), {}};
    } else {
      if (f[3] != cur->from || f[4] != cur->to) sc.fail("from/to changes inside motion " + std::to_string(id));
      const long long expected = static_cast<long long>(cur->q.size() / 4);
      if (sample != expected)
        sc.fail("sample " + std::to_string(sample) + " out of order, expected " + std::to_string(expected));
    }
    cur->q.insert(cur->q.end(), q, q + 4);
  }
  finish();
  if (motions.empty()) sc.fail_at(sc.line() > 0 ? sc.line() : 1, "no samples");
  return motions;
}

std::vector<Motion> read_hugmp_csv(const std::string& path, const HugmpOptions& options) {
  return parse_hugmp_csv(read_text_file(path, options.max_bytes), path, options);
}

bool looks_like_hugmp_csv(std::string_view text) { return text.starts_with("task,repetition,motion_id,"); }

std::vector<Motion> read_hugmp_file(const std::string& path, const HugmpOptions& options) {
  namespace fs = std::filesystem;
  HugmpOptions opts = options;
  if (opts.table.empty()) {
    const fs::path file = fs::absolute(fs::path(path));
    std::error_code ec;
    for (const fs::path& candidate : {file.parent_path().parent_path() / "motions.csv", file.parent_path() / "motions.csv"})
      if (fs::exists(candidate, ec)) {
        opts.table = read_hugmp_motions(candidate.string());
        break;
      }
  }
  return read_hugmp_csv(path, opts);
}

std::vector<Motion> read_hugmp_dir(const std::string& dir, const HugmpOptions& options) {
  namespace fs = std::filesystem;
  HugmpOptions opts = options;
  const fs::path table_path = fs::path(dir) / "motions.csv";
  std::error_code ec;
  if (opts.table.empty() && fs::exists(table_path, ec)) opts.table = read_hugmp_motions(table_path.string());
  const fs::path csv = fs::path(dir) / "csv";
  std::vector<std::string> files;
  if (fs::is_directory(csv, ec))
    for (const auto& e : fs::directory_iterator(csv, ec)) {
      const std::string name = e.path().filename().string();
      if (e.is_regular_file() && name.size() > 10 && name[0] == 'S' && name.ends_with("_trajs.csv"))
        files.push_back(e.path().string());
    }
  if (files.empty()) throw IoError(where(dir, 0, "no HuG-MP trajectory files (expected csv/S*_trajs.csv)"));
  std::sort(files.begin(), files.end());
  std::vector<Motion> all;
  for (const std::string& file : files) {
    opts.subject = options.subject.empty() ? "" : options.subject;
    auto part = read_hugmp_csv(file, opts);
    std::move(part.begin(), part.end(), std::back_inserter(all));
  }
  return all;
}

void hugmp_recompute_positions(const Chain& chain, Motion& motion) {
  if (chain.num_dofs() != 4 || chain.num_joints() != 2)
    throw InputError("hugmp_recompute_positions: chain '" + chain.name() + "' is not a HuG-MP chain");
  if (motion.angles.rows() != 4 || motion.angles.cols() != motion.frames() || motion.points() != 3)
    throw InputError("hugmp_recompute_positions: motion '" + motion.name + "' is not a HuG-MP motion");
  KinematicsWorkspace ws(chain);
  fill_positions(chain, ws, motion);
}

bool HugmpSelection::matches(const Motion& m) const {
  const auto tag = [&](const char* key) {
    const auto it = m.tags.find(key);
    return it == m.tags.end() ? std::string() : it->second;
  };
  if (subject && tag("subject") != *subject) return false;
  if (task && tag("task") != std::to_string(*task)) return false;
  if (repetition && tag("repetition") != std::to_string(*repetition)) return false;
  if (motion_id && tag("motion_id") != std::to_string(*motion_id)) return false;
  if (kind && tag("kind") != *kind) return false;
  if (to && tag("to") != *to) return false;
  return true;
}

std::vector<Motion> select_motions(const std::vector<Motion>& motions, const HugmpSelection& selection) {
  std::vector<Motion> out;
  for (const Motion& m : motions)
    if (selection.matches(m)) out.push_back(m);
  return out;
}

int hugmp_int_tag(const Motion& motion, const std::string& key) {
  const auto it = motion.tags.find(key);
  if (it == motion.tags.end()) throw InputError("motion '" + motion.name + "' has no tag '" + key + "'");
  int v = 0;
  const std::string& s = it->second;
  const auto [p, ec] = std::from_chars(s.data(), s.data() + s.size(), v);
  if (ec != std::errc() || p != s.data() + s.size())
    throw InputError("motion '" + motion.name + "': tag " + key + " = '" + s + "' is not an integer");
  return v;
}

SegmentedMotion hugmp_reach_and_return(const std::vector<Motion>& motions, std::string_view subject, int task,
                                       int repetition, int reach_id) {
  const Motion* a = nullptr;
  const Motion* b = nullptr;
  for (const Motion& m : motions) {
    const auto s = m.tags.find("subject");
    if (s == m.tags.end() || s->second != subject) continue;
    if (hugmp_int_tag(m, "task") != task || hugmp_int_tag(m, "repetition") != repetition) continue;
    const int id = hugmp_int_tag(m, "motion_id");
    if (id == reach_id) a = &m;
    if (id == reach_id + 1) b = &m;
  }
  const std::string what = std::string(subject) + " task " + std::to_string(task) + " repetition " +
                           std::to_string(repetition);
  if (!a) throw InputError(what + ": no motion " + std::to_string(reach_id));
  if (!b) throw InputError(what + ": no motion " + std::to_string(reach_id + 1) + " after it");
  if (a->tags.at("to") != b->tags.at("from"))
    throw InputError(what + ": motion " + std::to_string(reach_id) + " ends at " + a->tags.at("to") +
                     " but motion " + std::to_string(reach_id + 1) + " starts at " + b->tags.at("from"));
  SegmentedMotion out = concatenate_segments(*a, *b);
  out.motion.tags["motion_id"] = std::to_string(reach_id) + "+" + std::to_string(reach_id + 1);
  out.motion.tags["to"] = b->tags.at("to");
  out.motion.tags["target"] = a->tags.at("to");
  out.motion.tags["kind"] = a->tags.at("kind") + "+" + b->tags.at("kind");
  out.motion.name = hugmp_motion_name(subject, task, repetition, reach_id) + "+" + std::to_string(reach_id + 1);
  return out;
}

}  // namespace synergy::io
