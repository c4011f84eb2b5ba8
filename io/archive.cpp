#include "io/archive.hpp"

#include <fcntl.h>
#include <signal.h>
#include <unistd.h>

#include <algorithm>
#include <atomic>
#include <cerrno>
#include <chrono>
#include <cstdlib>
#include <cstring>
#include <ctime>
#include <filesystem>
#include <map>
#include <synergy/build_info.hpp>

namespace synergy::io {
namespace fs = std::filesystem;
namespace {

// ---- fault injection ---------------------------------------------------------------------------

std::mutex& hook_mutex() {
  static std::mutex m;
  return m;
}
// Shared, so that a stateful hook (counting steps) keeps its state across calls.
std::shared_ptr<std::function<void(std::string_view)>>& hook() {
  static std::shared_ptr<std::function<void(std::string_view)>> h;
  return h;
}

struct EnvKill {
  std::string step;
  long at = 0;
  long seen = 0;
};
EnvKill& env_kill() {
  static EnvKill k = [] {
    EnvKill e;
    if (const char* v = std::getenv("SYNERGY_ARCHIVE_KILL_AT")) {
      const std::string s = v;
      const size_t colon = s.rfind(':');
      if (colon != std::string::npos && colon > 0) {
        e.step = s.substr(0, colon);
        e.at = std::strtol(s.c_str() + colon + 1, nullptr, 10);
      }
    }
    return e;
  }();
  return k;
}

void fault(std::string_view step) {
  std::shared_ptr<std::function<void(std::string_view)>> h;
  {
    std::lock_guard lock(hook_mutex());
    h = hook();
    EnvKill& e = env_kill();
    if (e.at > 0 && step == e.step && ++e.seen == e.at) raise(SIGKILL);
  }
  if (h && *h) (*h)(step);
}

// ---- small helpers -------------------------------------------------------------------------------

std::vector<double> to_vector(const Eigen::VectorXd& v) { return {v.data(), v.data() + v.size()}; }
Eigen::VectorXd to_eigen(const std::vector<double>& v) {
  return Eigen::Map<const Eigen::VectorXd>(v.data(), static_cast<Eigen::Index>(v.size()));
}

std::vector<double> flatten(const std::vector<Eigen::Vector3d>& points) {
  std::vector<double> out;
  out.reserve(points.size() * 3);
  for (const auto& p : points) out.insert(out.end(), {p.x(), p.y(), p.z()});
  return out;
}

std::vector<Eigen::Vector3d> unflatten(const h5::Array<double>& a, const h5::Group& g, const std::string& name) {
  if (a.shape.size() != 2 || a.shape[1] != 3) throw IoError(g.where("dataset '" + name + "' must be an n × 3 array"));
  std::vector<Eigen::Vector3d> out(a.shape[0]);
  for (size_t i = 0; i < out.size(); ++i) out[i] = {a.data[3 * i], a.data[3 * i + 1], a.data[3 * i + 2]};
  return out;
}

void units(const h5::Dataset& d, const char* u) { d.set_attr("units", u); }

int to_int(std::int64_t v, const h5::Group& g, const std::string& what) {
  if (v < INT32_MIN || v > INT32_MAX) throw IoError(g.where(what + " " + std::to_string(v) + " is out of range"));
  return static_cast<int>(v);
}

void write_motion_group(const h5::Group& g, const Motion& m, const h5::DatasetOptions& o) {
  g.set_attr("name", m.name);
  g.set_attr("rate_hz", m.rate_hz);
  g.set_attr("frames", m.frames());
  g.set_attr("points", m.points());
  std::vector<std::string> roles;
  for (const Role r : m.roles) roles.emplace_back(role_name(r));
  g.write_strings("roles", roles);
  const auto frames = static_cast<size_t>(m.frames()), points = static_cast<size_t>(m.points());
  // Column f·P + p of the 3 × (F·P) matrix is a row-major (F, P, 3) array in memory.
  units(g.write_doubles("positions", m.positions.data(), {frames, points, 3}, o), "m");
  if (m.angles.size() > 0) {
    const auto dofs = static_cast<size_t>(m.angles.rows());
    // dofs × frames column-major is a row-major (F, n) array.
    units(g.write_doubles("angles", m.angles.data(), {static_cast<size_t>(m.angles.cols()), dofs}, o), "rad");
    g.write_strings("dof_names", m.dof_names);
  }
  const h5::Group tags = g.create_group("tags");
  for (const auto& [k, v] : m.tags) tags.set_attr(k, v);
}

Motion read_motion_group(const h5::Group& g) {
  Motion m;
  m.name = g.attr_string("name");
  m.rate_hz = g.attr_double("rate_hz");
  std::vector<Role> roles;
  for (const std::string& r : g.read_strings("roles")) {
    const auto role = parse_role(r);
    if (!role) throw IoError(g.where("unknown role '" + r + "'"));
    roles.push_back(*role);
  }
  const h5::Array<double> pos = g.read_doubles("positions");
  if (pos.shape.size() != 3 || pos.shape[1] != roles.size() || pos.shape[2] != 3)
    throw IoError(g.where("positions must be frames × " + std::to_string(roles.size()) + " × 3"));
  const int frames = static_cast<int>(pos.shape[0]);
  m.resize(frames, roles);
  if (!pos.data.empty()) std::copy(pos.data.begin(), pos.data.end(), m.positions.data());
  if (g.has("angles")) {
    const h5::Array<double> ang = g.read_doubles("angles");
    if (ang.shape.size() != 2 || ang.shape[0] != static_cast<size_t>(frames))
      throw IoError(g.where("angles must be frames × dofs"));
    m.angles = Eigen::Map<const Eigen::MatrixXd>(ang.data.data(), static_cast<Eigen::Index>(ang.shape[1]), frames);
    m.dof_names = g.read_strings("dof_names");
  }
  if (g.has("tags")) {
    const h5::Group tags = g.open_group("tags");
    for (const std::string& k : tags.attr_names()) m.tags[k] = tags.attr_string(k);
  }
  return m;
}

void write_chain_group(const h5::Group& g, const ChainRecord& c) {
  g.set_attr("name", c.name);
  g.set_attr("text", c.text);
  g.write_strings("joint_names", c.joint_names);
  g.write_strings("joint_roles", c.joint_roles);
  units(g.write_doubles("joint_offsets", flatten(c.joint_offsets).data(), {c.joint_offsets.size(), 3}), "m");
  g.write_ints("dof_joint", c.dof_joint);
  g.write_strings("dof_names", c.dof_names);
  units(g.write_doubles("dof_axes", flatten(c.dof_axes).data(), {c.dof_axes.size(), 3}), "1");
  units(g.write_doubles("dof_lower", c.dof_lower), "rad");
  units(g.write_doubles("dof_upper", c.dof_upper), "rad");
  units(g.write_doubles("end_offset", {c.end_offset.x(), c.end_offset.y(), c.end_offset.z()}), "m");
}

ChainRecord read_chain_group(const h5::Group& g) {
  ChainRecord c;
  c.name = g.attr_string("name");
  c.text = g.attr_string("text");
  c.joint_names = g.read_strings("joint_names");
  c.joint_roles = g.read_strings("joint_roles");
  c.joint_offsets = unflatten(g.read_doubles("joint_offsets"), g, "joint_offsets");
  c.dof_joint = g.read_ints("dof_joint").data;
  c.dof_names = g.read_strings("dof_names");
  c.dof_axes = unflatten(g.read_doubles("dof_axes"), g, "dof_axes");
  c.dof_lower = g.read_doubles("dof_lower").data;
  c.dof_upper = g.read_doubles("dof_upper").data;
  const auto e = g.read_doubles("end_offset").data;
  if (e.size() != 3) throw IoError(g.where("end_offset must have 3 entries"));
  c.end_offset = {e[0], e[1], e[2]};
  return c;
}

const char* const kFixedCell[] = {"model", "ik", "searcher", "training_set", "seed"};

CellCoordinates read_cell(const h5::Group& run) {
  const h5::Group g = run.open_group("cell");
  CellCoordinates c;
  c.model = g.attr_string("model");
  c.ik = g.attr_string("ik");
  c.searcher = g.attr_string("searcher");
  c.training_set = g.attr_string("training_set");
  c.seed = g.attr_uint("seed");
  for (const std::string& k : g.attr_names())
    if (std::find(std::begin(kFixedCell), std::end(kFixedCell), k) == std::end(kFixedCell))
      c.extra[k] = g.attr_string(k);
  return c;
}

RunStatus parse_status(const h5::Group& g) {
  const std::string s = g.attr_string("status");
  if (s == "ok") return RunStatus::Ok;
  if (s == "failed") return RunStatus::Failed;
  throw IoError(g.where("status '" + s + "' is neither 'ok' nor 'failed'"));
}

// ---- files on disk ---------------------------------------------------------------------------------

std::string host_name() {
  char buf[256] = {};
  if (gethostname(buf, sizeof buf - 1) != 0) return "unknown";
  std::string h = buf;
  for (char& c : h)
    if (!((c >= 'a' && c <= 'z') || (c >= 'A' && c <= 'Z') || (c >= '0' && c <= '9') || c == '.' || c == '-')) c = '_';
  return h.empty() ? "unknown" : h;
}

void sync_path(const std::string& path, bool directory) {
  const int fd = ::open(path.c_str(), directory ? (O_RDONLY | O_DIRECTORY) : O_RDONLY);
  if (fd < 0) throw IoError(path + ": cannot open to sync: " + std::strerror(errno));
  const int rc = ::fsync(fd);
  const int err = errno;
  ::close(fd);
  if (rc != 0) throw IoError(path + ": fsync failed: " + std::strerror(err));
}

std::string temporary_name(const std::string& folder, const std::string& final_name) {
  static std::atomic<long> counter{0};
  return (fs::path(folder) / (".tmp~" + host_name() + "~" + std::to_string(getpid()) + "~" +
                              std::to_string(counter.fetch_add(1)) + "~" + final_name))
      .string();
}

void rename_into_place(const std::string& from, const std::string& to) {
  if (std::rename(from.c_str(), to.c_str()) != 0)
    throw IoError(to + ": cannot rename " + from + " into place: " + std::strerror(errno));
}

/// Writes FOLDER/final_name through a temporary file: write, close, fsync, rename, fsync FOLDER.
template <typename WriteFn>
void commit_file(const std::string& folder, const std::string& final_name, const std::string& step,
                 const CommitOptions& options, WriteFn&& write) {
  fault(step + ":begin");
  std::error_code ec;
  fs::create_directories(folder, ec);
  if (ec) throw IoError(folder + ": cannot create the folder: " + ec.message());
  const std::string tmp = temporary_name(folder, final_name);
  try {
    {
      h5::File f = h5::File::create(tmp, true);
      fault(step + ":open");
      write(f);
      f.close();
    }
    fault(step + ":written");
    if (options.sync) sync_path(tmp, false);
    fault(step + ":synced");
    rename_into_place(tmp, (fs::path(folder) / final_name).string());
  } catch (...) {
    fs::remove(tmp, ec);
    throw;
  }
  fault(step + ":renamed");
  if (options.sync) sync_path(folder, true);
  fault(step + ":committed");
}

std::vector<std::string> ids_with(const std::string& folder, const std::string& prefix) {
  std::vector<std::string> ids;
  std::error_code ec;
  if (!fs::is_directory(folder, ec)) return ids;
  for (const auto& entry : fs::directory_iterator(folder, ec)) {
    const std::string name = entry.path().filename().string();
    if (name.size() <= prefix.size() + 3 || name.compare(0, prefix.size(), prefix) != 0 ||
        name.compare(name.size() - 3, 3, ".h5") != 0)
      continue;
    std::string id = name.substr(prefix.size(), name.size() - prefix.size() - 3);
    if (validate_id(id).empty()) ids.push_back(std::move(id));
  }
  std::sort(ids.begin(), ids.end());
  return ids;
}

std::string run_file(const std::string& folder, const std::string& id) {
  return (fs::path(folder) / ("run-" + id + ".h5")).string();
}
std::string motion_file(const std::string& folder, const std::string& id) {
  return (fs::path(folder) / ("motion-" + id + ".h5")).string();
}
std::string provenance_file(const std::string& folder) { return (fs::path(folder) / "provenance.h5").string(); }

void check_format(const h5::Group& root) {
  if (!root.has_attr("format_version")) throw IoError(root.where("not a synergy archive (no format_version)"));
  const std::int64_t v = root.attr_int("format_version");
  if (v > kArchiveFormatVersion)
    throw IoError(root.where("archive format " + std::to_string(v) + " is newer than this program's (" +
                             std::to_string(kArchiveFormatVersion) + ")"));
}

}  // namespace

void set_archive_fault_hook(std::function<void(std::string_view)> h) {
  std::lock_guard lock(hook_mutex());
  hook() = h ? std::make_shared<std::function<void(std::string_view)>>(std::move(h)) : nullptr;
}

std::string utc_now() {
  const std::time_t now = std::time(nullptr);
  std::tm tm{};
  gmtime_r(&now, &tm);
  char buf[32];
  std::strftime(buf, sizeof buf, "%Y-%m-%dT%H:%M:%SZ", &tm);
  return buf;
}

Provenance current_provenance() {
  Provenance p;
  p.program_version = build_info::kVersion;
  p.git_commit = build_info::kGitCommit;
  p.git_dirty = build_info::kGitDirty;
  p.hdf5_version = h5::library_version();
  p.host = host_name();
  p.start_time = utc_now();
  return p;
}

// ---- layout ------------------------------------------------------------------------------------

void write_provenance(const h5::Group& root, const Provenance& p) {
  root.set_attr("format_version", p.format_version);
  root.set_attr("program_version", p.program_version);
  root.set_attr("git_commit", p.git_commit);
  root.set_attr("git_dirty", p.git_dirty);
  root.set_attr("hdf5_version", p.hdf5_version);
  root.set_attr("host", p.host);
  root.set_attr("start_time", p.start_time);
  root.set_attr("end_time", p.end_time);
  root.set_attr("study_file", p.study_file);
  root.set_attr("resolved_config", p.resolved_config);
  root.set_attr("master_seed", p.master_seed);
}

Provenance read_provenance(const h5::Group& root) {
  check_format(root);
  Provenance p;
  p.format_version = static_cast<int>(root.attr_int("format_version"));
  p.program_version = root.attr_string("program_version");
  p.git_commit = root.attr_string("git_commit");
  p.git_dirty = root.attr_bool("git_dirty");
  p.hdf5_version = root.attr_string("hdf5_version");
  p.host = root.attr_string("host");
  p.start_time = root.attr_string("start_time");
  p.end_time = root.attr_string("end_time");
  p.study_file = root.attr_string("study_file");
  p.resolved_config = root.attr_string("resolved_config");
  p.master_seed = root.attr_uint("master_seed");
  return p;
}

void write_run(const h5::Group& runs, const RunRecord& run, const h5::DatasetOptions& o) {
  if (const std::string e = validate(run); !e.empty()) throw IoError(runs.where(e));
  const h5::Group g = runs.create_group(run.run_id);
  g.set_attr("run_id", run.run_id);
  g.set_attr("status", std::string(run_status_name(run.status)));
  g.set_attr("message", run.message);
  g.set_attr("stop_reason", run.stop_reason);
  g.set_attr("wall_time_s", run.wall_time_s);
  g.set_attr("evaluations", run.evaluations);
  g.set_attr("model", run.model);
  g.set_attr("ik", run.ik);
  g.set_attr("best_distance_m", run.best_distance);

  const h5::Group cell = g.create_group("cell");
  cell.set_attr("model", run.cell.model);
  cell.set_attr("ik", run.cell.ik);
  cell.set_attr("searcher", run.cell.searcher);
  cell.set_attr("training_set", run.cell.training_set);
  cell.set_attr("seed", run.cell.seed);
  for (const auto& [k, v] : run.cell.extra) cell.set_attr(k, v);

  g.write_doubles("best_parameters", to_vector(run.best_parameters));
  g.write_strings("parameter_names", run.parameter_names);
  g.write_doubles("parameter_lower", to_vector(run.parameter_lower));
  g.write_doubles("parameter_upper", to_vector(run.parameter_upper));

  const h5::Group h = g.create_group("history");
  const size_t n = run.history.size();
  std::vector<std::int64_t> generation(n), evaluations(n);
  std::vector<double> best(n), mean(n), worst(n), acceptance(n), step(n);
  for (size_t i = 0; i < n; ++i) {
    const GenerationRecord& r = run.history[i];
    generation[i] = r.generation;
    evaluations[i] = r.evaluations;
    best[i] = r.best;
    mean[i] = r.mean;
    worst[i] = r.worst;
    acceptance[i] = r.acceptance_rate;
    step[i] = r.step_size;
  }
  h.write_ints("generation", generation, o);
  h.write_ints("evaluations", evaluations, o);
  units(h.write_doubles("best", best, o), "m");
  units(h.write_doubles("mean", mean, o), "m");
  units(h.write_doubles("worst", worst, o), "m");
  units(h.write_doubles("acceptance_rate", acceptance, o), "1");
  units(h.write_doubles("step_size", step, o), "parameter units");

  const h5::Group ik = g.create_group("ik");
  ik.set_attr("name", run.ik);
  ik.set_attr("jt_gain", run.ik_options.jt_gain);
  ik.set_attr("njt_speed", run.ik_options.njt_speed);
  ik.set_attr("svd_gain", run.ik_options.svd_gain);
  ik.set_attr("svd_min_singular", run.ik_options.svd_min_singular);
  ik.set_attr("dls_gain", run.ik_options.dls_gain);
  ik.set_attr("dls_damping", run.ik_options.dls_damping);

  const h5::Group c = g.create_group("controller");
  c.set_attr("rate_hz", run.controller.rate_hz);
  c.set_attr("dt_s", 1.0 / run.controller.rate_hz);
  c.set_attr("reach_tolerance", run.controller.reach_tolerance);
  c.set_attr("clamp_limits", run.controller.clamp_limits);
  c.set_attr("hold_on_reach", run.controller.hold_on_reach);
  c.set_attr("max_frames", run.controller.max_frames);
  c.set_attr("stall_speed", run.controller.stall_speed);
  c.set_attr("stall_frames", run.controller.stall_frames);

  const h5::Group ss = g.create_group("syntheses");
  ss.set_attr("count", static_cast<std::int64_t>(run.syntheses.size()));
  for (size_t i = 0; i < run.syntheses.size(); ++i) {
    const SynthesisRecord& s = run.syntheses[i];
    const h5::Group sg = ss.create_group(std::to_string(i));
    sg.set_attr("motion_id", s.motion_id);
    sg.set_attr("frames", s.frames);
    sg.set_attr("distance_m", s.distance);
    sg.set_attr("stop_reason", s.stop_reason);
    sg.set_attr("held_from_frame", s.held_from_frame);
    sg.set_attr("final_error_m", s.final_error);
    units(sg.write_doubles("theta0", to_vector(s.theta0)), "rad");
    std::vector<double> targets;
    std::vector<std::int64_t> begins;
    for (const SubMovement& m : s.task.targets) {
      targets.insert(targets.end(), {m.target.x(), m.target.y(), m.target.z()});
      begins.push_back(m.begin_frame);
    }
    units(sg.write_doubles("targets", targets.data(), {s.task.targets.size(), 3}), "m");
    units(sg.write_ints("begin_frames", begins), "frame");
    write_chain_group(sg.create_group("chain"), s.chain);
    write_motion_group(sg.create_group("motion"), s.motion, o);
  }
}

RunRecord read_run(const h5::Group& runs, const std::string& id) {
  const h5::Group g = runs.open_group(id);
  RunRecord run;
  run.run_id = g.attr_string("run_id");
  run.status = parse_status(g);
  run.message = g.attr_string("message");
  run.stop_reason = g.attr_string("stop_reason");
  run.wall_time_s = g.attr_double("wall_time_s");
  run.evaluations = g.attr_int("evaluations");
  run.model = g.attr_string("model");
  run.ik = g.attr_string("ik");
  run.best_distance = g.attr_double("best_distance_m");
  run.cell = read_cell(g);
  run.best_parameters = to_eigen(g.read_doubles("best_parameters").data);
  run.parameter_names = g.read_strings("parameter_names");
  run.parameter_lower = to_eigen(g.read_doubles("parameter_lower").data);
  run.parameter_upper = to_eigen(g.read_doubles("parameter_upper").data);

  const h5::Group h = g.open_group("history");
  const auto generation = h.read_ints("generation").data;
  const auto evaluations = h.read_ints("evaluations").data;
  const auto best = h.read_doubles("best").data, mean = h.read_doubles("mean").data,
             worst = h.read_doubles("worst").data, acceptance = h.read_doubles("acceptance_rate").data,
             step = h.read_doubles("step_size").data;
  const size_t n = generation.size();
  if (evaluations.size() != n || best.size() != n || mean.size() != n || worst.size() != n || acceptance.size() != n ||
      step.size() != n)
    throw IoError(h.where("history datasets differ in length"));
  run.history.resize(n);
  for (size_t i = 0; i < n; ++i)
    run.history[i] = {generation[i], evaluations[i], best[i], mean[i], worst[i], acceptance[i], step[i]};

  const h5::Group ik = g.open_group("ik");
  run.ik_options.jt_gain = ik.attr_double("jt_gain");
  run.ik_options.njt_speed = ik.attr_double("njt_speed");
  run.ik_options.svd_gain = ik.attr_double("svd_gain");
  run.ik_options.svd_min_singular = ik.attr_double("svd_min_singular");
  run.ik_options.dls_gain = ik.attr_double("dls_gain");
  run.ik_options.dls_damping = ik.attr_double("dls_damping");

  const h5::Group c = g.open_group("controller");
  run.controller.rate_hz = c.attr_double("rate_hz");
  run.controller.reach_tolerance = c.attr_double("reach_tolerance");
  run.controller.clamp_limits = c.attr_bool("clamp_limits");
  run.controller.hold_on_reach = c.attr_bool("hold_on_reach");
  run.controller.max_frames = to_int(c.attr_int("max_frames"), c, "max_frames");
  run.controller.stall_speed = c.attr_double("stall_speed");
  run.controller.stall_frames = to_int(c.attr_int("stall_frames"), c, "stall_frames");

  const h5::Group ss = g.open_group("syntheses");
  const std::int64_t count = ss.attr_int("count");
  for (std::int64_t i = 0; i < count; ++i) {
    const h5::Group sg = ss.open_group(std::to_string(i));
    SynthesisRecord s;
    s.motion_id = sg.attr_string("motion_id");
    s.frames = to_int(sg.attr_int("frames"), sg, "frames");
    s.distance = sg.attr_double("distance_m");
    s.stop_reason = sg.attr_string("stop_reason");
    s.held_from_frame = to_int(sg.attr_int("held_from_frame"), sg, "held_from_frame");
    s.final_error = sg.attr_double("final_error_m");
    s.theta0 = to_eigen(sg.read_doubles("theta0").data);
    const h5::Array<double> targets = sg.read_doubles("targets");
    const auto begins = sg.read_ints("begin_frames").data;
    const auto points = unflatten(targets, sg, "targets");
    if (points.size() != begins.size()) throw IoError(sg.where("targets and begin_frames differ in length"));
    for (size_t k = 0; k < points.size(); ++k)
      s.task.targets.push_back({points[k], to_int(begins[k], sg, "begin frame")});
    s.chain = read_chain_group(sg.open_group("chain"));
    s.motion = read_motion_group(sg.open_group("motion"));
    run.syntheses.push_back(std::move(s));
  }
  return run;
}

RunSummary read_run_summary(const h5::Group& runs, const std::string& id) {
  const h5::Group g = runs.open_group(id);
  RunSummary s;
  s.run_id = g.attr_string("run_id");
  s.cell = read_cell(g);
  s.status = parse_status(g);
  s.message = g.attr_string("message");
  s.stop_reason = g.attr_string("stop_reason");
  s.best_distance = g.attr_double("best_distance_m");
  s.wall_time_s = g.attr_double("wall_time_s");
  s.evaluations = g.attr_int("evaluations");
  s.best_parameters = to_eigen(g.read_doubles("best_parameters").data);
  s.source = g.file_name();
  return s;
}

void write_motion(const h5::Group& motions, const ReferenceMotion& motion, const h5::DatasetOptions& o) {
  if (const std::string e = validate_id(motion.id); !e.empty()) throw IoError(motions.where("motion " + e));
  if (const std::string e = motion.motion.validate(); !e.empty())
    throw IoError(motions.where("motion '" + motion.id + "': " + e));
  write_motion_group(motions.create_group(motion.id), motion.motion, o);
}

ReferenceMotion read_motion(const h5::Group& motions, const std::string& id) {
  return {id, read_motion_group(motions.open_group(id))};
}

// ---- folder ------------------------------------------------------------------------------------

std::string runs_folder(const std::string& archive_path) { return archive_path + ".runs"; }

void commit_run(const std::string& folder, const RunRecord& run, const CommitOptions& options) {
  if (const std::string e = validate(run); !e.empty()) throw IoError(folder + ": " + e);
  commit_file(folder, "run-" + run.run_id + ".h5", "run", options, [&](const h5::File& f) {
    f.set_attr("format", "synergy-run");
    f.set_attr("format_version", kArchiveFormatVersion);
    write_run(f.create_group("runs"), run, options.datasets);
  });
}

void commit_motion(const std::string& folder, const ReferenceMotion& motion, const CommitOptions& options) {
  if (const std::string e = validate_id(motion.id); !e.empty()) throw IoError(folder + ": motion " + e);
  commit_file(folder, "motion-" + motion.id + ".h5", "motion", options, [&](const h5::File& f) {
    f.set_attr("format", "synergy-motion");
    f.set_attr("format_version", kArchiveFormatVersion);
    write_motion(f.create_group("motions"), motion, options.datasets);
  });
}

void commit_provenance(const std::string& folder, const Provenance& provenance, const CommitOptions& options) {
  commit_file(folder, "provenance.h5", "provenance", options, [&](const h5::File& f) {
    write_provenance(f, provenance);
    f.set_attr("format", "synergy-provenance");
  });
}

std::vector<std::string> committed_run_ids(const std::string& folder) { return ids_with(folder, "run-"); }
std::vector<std::string> committed_motion_ids(const std::string& folder) { return ids_with(folder, "motion-"); }

int remove_stale_temporaries(const std::string& folder) {
  std::error_code ec;
  if (!fs::is_directory(folder, ec)) return 0;
  const std::string host = host_name();
  int removed = 0;
  std::vector<fs::path> stale;
  for (const auto& entry : fs::directory_iterator(folder, ec)) {
    const std::string name = entry.path().filename().string();
    if (name.rfind(".tmp~", 0) != 0) continue;
    const size_t a = name.find('~'), b = name.find('~', a + 1), c = name.find('~', b + 1);
    if (b == std::string::npos || c == std::string::npos || name.substr(a + 1, b - a - 1) != host) continue;
    const long pid = std::strtol(name.substr(b + 1, c - b - 1).c_str(), nullptr, 10);
    const bool alive = pid > 0 && pid != getpid() && (kill(static_cast<pid_t>(pid), 0) == 0 || errno == EPERM);
    if (!alive) stale.push_back(entry.path());
  }
  for (const fs::path& p : stale)
    if (fs::remove(p, ec)) ++removed;
  return removed;
}

MergeSummary merge_archive(const std::string& archive_path, const std::vector<std::string>& extra_folders,
                           const CommitOptions& options) {
  const auto t0 = std::chrono::steady_clock::now();
  MergeSummary summary;
  summary.path = archive_path;
  std::error_code ec;
  const bool have_archive = fs::is_regular_file(archive_path, ec);
  const std::string own = runs_folder(archive_path);
  std::vector<std::string> folders;
  if (fs::is_directory(own, ec)) folders.push_back(own);
  for (const std::string& f : extra_folders) {
    if (!fs::is_directory(f, ec)) throw IoError(f + ": not a folder of committed runs");
    if (fs::equivalent(f, own, ec)) continue;
    folders.push_back(f);
  }
  if (!have_archive && folders.empty()) throw IoError(archive_path + ": no archive and no " + own + " to merge");

  // Provenance: the study's own folder, else the archive, else the first contributor that has one.
  Provenance provenance;
  std::string provenance_source;
  if (fs::is_regular_file(provenance_file(own), ec))
    provenance_source = provenance_file(own);
  else if (have_archive)
    provenance_source = archive_path;
  else
    for (const std::string& f : folders)
      if (fs::is_regular_file(provenance_file(f), ec)) {
        provenance_source = provenance_file(f);
        break;
      }
  if (provenance_source.empty())
    throw IoError(archive_path + ": no provenance.h5 in any folder to merge and no existing archive");
  provenance = read_provenance(h5::File::open_read(provenance_source));

  const std::string dir = fs::absolute(archive_path).parent_path().string();
  remove_stale_temporaries(dir);  // an earlier merge that was killed
  const std::string tmp = temporary_name(dir, fs::path(archive_path).filename().string());
  std::set<std::string> runs, motions, archived;
  try {
    {
      h5::File out = h5::File::create(tmp, true);
      write_provenance(out, provenance);
      out.set_attr("format", "synergy-archive");
      out.set_attr("merged_time", utc_now());
      const h5::Group out_runs = out.create_group("runs");
      const h5::Group out_motions = out.create_group("motions");
      std::vector<std::string> sources;
      if (have_archive) {
        sources.push_back(archive_path);
        const h5::File in = h5::File::open_read(archive_path);
        check_format(in);
        if (in.has_group("motions")) {
          const h5::Group g = in.open_group("motions");
          for (const std::string& id : g.children())
            if (motions.insert(id).second) g.copy_to(id, out_motions, id);
        }
        if (in.has_group("runs")) {
          const h5::Group g = in.open_group("runs");
          for (const std::string& id : g.children())
            if (runs.insert(id).second) g.copy_to(id, out_runs, id);
        }
        archived = runs;
      }
      for (const std::string& folder : folders) {
        sources.push_back(folder);
        for (const std::string& id : committed_motion_ids(folder)) {
          if (!motions.insert(id).second) continue;
          const h5::File in = h5::File::open_read(motion_file(folder, id));
          in.open_group("motions").copy_to(id, out_motions, id);
        }
        for (const std::string& id : committed_run_ids(folder)) {
          if (!runs.insert(id).second) {
            // The study's own folder is kept after merging, so its runs are expected in the archive.
            if (!(folder == own && archived.count(id))) ++summary.duplicate_runs;
            continue;
          }
          const h5::File in = h5::File::open_read(run_file(folder, id));
          check_format(in);
          in.open_group("runs").copy_to(id, out_runs, id);
        }
      }
      out.write_strings("merged_sources", sources);
      summary.sources = sources;
      out.close();
    }
    fault("merge:written");
    if (options.sync) sync_path(tmp, false);
    rename_into_place(tmp, archive_path);
  } catch (...) {
    fs::remove(tmp, ec);
    throw;
  }
  fault("merge:renamed");
  if (options.sync) sync_path(dir, true);
  summary.runs = static_cast<int>(runs.size());
  summary.motions = static_cast<int>(motions.size());
  summary.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  return summary;
}

// ---- reader --------------------------------------------------------------------------------------

ArchiveReader::ArchiveReader(const std::string& path) {
  std::error_code ec;
  if (fs::is_directory(path, ec)) {
    folder_ = path;
  } else {
    if (fs::is_regular_file(path, ec)) file_path_ = path;
    if (fs::is_directory(runs_folder(path), ec)) folder_ = runs_folder(path);
  }
  if (file_path_.empty() && folder_.empty())
    throw IoError(path + ": no archive there (neither the file nor " + runs_folder(path) + ")");
  if (!file_path_.empty()) {
    file_ = std::make_shared<h5::File>(h5::File::open_read(file_path_));
    provenance_ = read_provenance(*file_);
    has_provenance_ = true;
    if (file_->has_group("runs"))
      for (const std::string& id : file_->open_group("runs").children()) file_runs_.insert(id);
    if (file_->has_group("motions"))
      for (const std::string& id : file_->open_group("motions").children()) file_motions_.insert(id);
  }
  if (!folder_.empty()) {
    for (const std::string& id : committed_run_ids(folder_))
      if (!file_runs_.count(id)) folder_runs_.insert(id);
    for (const std::string& id : committed_motion_ids(folder_))
      if (!file_motions_.count(id)) folder_motions_.insert(id);
    if (!has_provenance_ && fs::is_regular_file(provenance_file(folder_), ec)) {
      provenance_ = read_provenance(h5::File::open_read(provenance_file(folder_)));
      has_provenance_ = true;
    }
  }
}

std::vector<std::string> ArchiveReader::run_ids() const {
  std::set<std::string> all = file_runs_;
  all.insert(folder_runs_.begin(), folder_runs_.end());
  return {all.begin(), all.end()};
}

std::vector<std::string> ArchiveReader::motion_ids() const {
  std::set<std::string> all = file_motions_;
  all.insert(folder_motions_.begin(), folder_motions_.end());
  return {all.begin(), all.end()};
}

bool ArchiveReader::has_run(const std::string& id) const { return file_runs_.count(id) || folder_runs_.count(id); }
bool ArchiveReader::has_motion(const std::string& id) const {
  return file_motions_.count(id) || folder_motions_.count(id);
}

namespace {

/// `read(group, id)` on `kind` ("runs" or "motions") of the consolidated file when it holds `id`,
/// else of the id's committed file in the folder (format checked either way, as on open).
template <typename Read>
auto read_entry(const std::shared_ptr<h5::File>& file, bool in_file, bool in_folder, const std::string& folder_file,
                const char* kind, const std::string& id, const std::string& where, Read read) {
  if (in_file) return read(file->open_group(kind), id);
  if (in_folder) {
    const h5::File f = h5::File::open_read(folder_file);
    check_format(f);
    return read(f.open_group(kind), id);
  }
  throw IoError(where + ": no " + (std::string(kind) == "runs" ? "run" : "motion") + " '" + id + "'");
}

}  // namespace

RunRecord ArchiveReader::run(const std::string& id) const {
  return read_entry(file_, file_runs_.count(id) > 0, folder_runs_.count(id) > 0, run_file(folder_, id), "runs", id,
                    file_path_.empty() ? folder_ : file_path_, read_run);
}

RunSummary ArchiveReader::summary(const std::string& id) const {
  return read_entry(file_, file_runs_.count(id) > 0, folder_runs_.count(id) > 0, run_file(folder_, id), "runs", id,
                    file_path_.empty() ? folder_ : file_path_, read_run_summary);
}

ReferenceMotion ArchiveReader::motion(const std::string& id) const {
  return read_entry(file_, file_motions_.count(id) > 0, folder_motions_.count(id) > 0, motion_file(folder_, id),
                    "motions", id, file_path_.empty() ? folder_ : file_path_, read_motion);
}

// ---- writer --------------------------------------------------------------------------------------

std::string ArchiveWriterOptions::validate() const {
  if (queue_capacity < 1) return "queue_capacity: 0: must be >= 1";
  if (const std::string e = commit.datasets.validate(); !e.empty()) return "commit.datasets." + e;
  return {};
}

ArchiveWriter::ArchiveWriter(std::string archive_path, Provenance provenance, ArchiveWriterOptions options)
    : archive_(std::move(archive_path)),
      folder_(runs_folder(archive_)),
      provenance_(std::move(provenance)),
      options_(std::move(options)) {
  if (const std::string e = options_.validate(); !e.empty()) throw IoError(archive_ + ": writer options: " + e);
  std::error_code ec;
  const bool have_archive = fs::is_regular_file(archive_, ec);
  if (!options_.resume) {
    if (fs::exists(archive_, ec)) throw IoError(archive_ + ": exists (resume it or choose another output)");
    if (!committed_run_ids(folder_).empty())
      throw IoError(folder_ + ": holds committed runs of an earlier study (resume it or choose another output)");
  }
  fs::create_directories(folder_, ec);
  if (ec) throw IoError(folder_ + ": cannot create the folder: " + ec.message());
  remove_stale_temporaries(folder_);
  for (const std::string& id : committed_run_ids(folder_)) committed_.insert(id);
  for (const std::string& id : committed_motion_ids(folder_)) motions_.insert(id);
  bool keep = false;
  if (options_.resume) {
    if (have_archive) {
      const h5::File f = h5::File::open_read(archive_);
      if (f.has_group("runs"))
        for (const std::string& id : f.open_group("runs").children()) committed_.insert(id);
      if (f.has_group("motions"))
        for (const std::string& id : f.open_group("motions").children()) motions_.insert(id);
      provenance_ = read_provenance(f);
      keep = true;
    }
    if (fs::is_regular_file(provenance_file(folder_), ec)) {
      provenance_ = read_provenance(h5::File::open_read(provenance_file(folder_)));
      keep = true;
    }
  }
  provenance_.end_time.clear();
  if (!keep) commit_provenance(folder_, provenance_, options_.commit);
  thread_ = std::thread([this] { loop(); });
}

ArchiveWriter::~ArchiveWriter() {
  {
    std::lock_guard lock(mutex_);
    stopping_ = true;
  }
  changed_.notify_all();
  if (thread_.joinable()) thread_.join();
}

void ArchiveWriter::loop() {
  std::unique_lock lock(mutex_);
  for (;;) {
    changed_.wait(lock, [&] { return !queue_.empty() || stopping_; });
    if (queue_.empty()) return;
    Item item = std::move(queue_.front());
    queue_.pop_front();
    busy_ = true;
    lock.unlock();
    changed_.notify_all();  // room in the queue
    std::exception_ptr error;
    const auto t0 = std::chrono::steady_clock::now();
    try {
      if (item.is_run)
        commit_run(folder_, item.run, options_.commit);
      else
        commit_motion(folder_, item.motion, options_.commit);
    } catch (...) {
      error = std::current_exception();
    }
    const double seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    lock.lock();
    busy_ = false;
    if (error) {
      if (!error_) error_ = error;
      queue_.clear();
    } else if (item.is_run) {
      committed_.insert(item.run.run_id);
      ++stats_.runs;
      stats_.commit_seconds += seconds;
      stats_.max_commit_seconds = std::max(stats_.max_commit_seconds, seconds);
    } else {
      ++stats_.motions;
    }
    changed_.notify_all();
  }
}

void ArchiveWriter::rethrow_locked() const {
  if (error_) std::rethrow_exception(error_);
}

std::vector<std::string> ArchiveWriter::committed_runs() const {
  std::lock_guard lock(mutex_);
  return {committed_.begin(), committed_.end()};
}

bool ArchiveWriter::is_committed(const std::string& run_id) const {
  std::lock_guard lock(mutex_);
  return committed_.count(run_id) > 0;
}

void ArchiveWriter::add_motion(ReferenceMotion motion) {
  if (const std::string e = validate_id(motion.id); !e.empty()) throw IoError(folder_ + ": motion " + e);
  if (const std::string e = motion.motion.validate(); !e.empty())
    throw IoError(folder_ + ": motion '" + motion.id + "': " + e);
  std::unique_lock lock(mutex_);
  rethrow_locked();
  if (finished_) throw std::logic_error("ArchiveWriter::add_motion after finish()");
  if (!motions_.insert(motion.id).second) return;
  changed_.wait(lock, [&] { return queue_.size() < options_.queue_capacity || error_; });
  rethrow_locked();
  Item item;
  item.is_run = false;
  item.motion = std::move(motion);
  queue_.push_back(std::move(item));
  changed_.notify_all();
}

void ArchiveWriter::submit(RunRecord run) {
  if (const std::string e = validate(run); !e.empty()) throw IoError(folder_ + ": " + e);
  std::unique_lock lock(mutex_);
  rethrow_locked();
  if (finished_) throw std::logic_error("ArchiveWriter::submit after finish()");
  changed_.wait(lock, [&] { return queue_.size() < options_.queue_capacity || error_; });
  rethrow_locked();
  Item item;
  item.run = std::move(run);
  queue_.push_back(std::move(item));
  changed_.notify_all();
}

void ArchiveWriter::flush() {
  std::unique_lock lock(mutex_);
  changed_.wait(lock, [&] { return (queue_.empty() && !busy_) || error_; });
  rethrow_locked();
}

MergeSummary ArchiveWriter::finish() {
  flush();
  {
    std::lock_guard lock(mutex_);
    finished_ = true;
  }
  provenance_.end_time = utc_now();
  commit_provenance(folder_, provenance_, options_.commit);
  if (!options_.merge_on_finish) return {};
  return merge_archive(archive_, {}, options_.commit);
}

ArchiveWriter::Stats ArchiveWriter::stats() const {
  std::lock_guard lock(mutex_);
  return stats_;
}

}  // namespace synergy::io
