#include <synergy/archive/archive_layout.hpp>
#include <synergy/archive/integrity.hpp>

#include <synergy/core/validation.hpp>

#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <initializer_list>
#include <string_view>
#include <cstdint>

namespace synergy::archive {
namespace {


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
  if (a.shape.size() != 2 || a.shape[1] != 3) throw io::IoError(g.where("dataset '" + name + "' must be an n × 3 array"));
  std::vector<Eigen::Vector3d> out(a.shape[0]);
  for (size_t i = 0; i < out.size(); ++i) out[i] = {a.data[3 * i], a.data[3 * i + 1], a.data[3 * i + 2]};
  return out;
}

void units(const h5::Dataset& d, const char* u) { d.set_attr("units", u); }

int to_int(std::int64_t v, const h5::Group& g, const std::string& what) {
  if (v < INT32_MIN || v > INT32_MAX) throw io::IoError(g.where(what + " " + std::to_string(v) + " is out of range"));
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

/// A stored frame rate: finite, in [kMinRateHz, kMaxRateHz].
double checked_rate(const h5::Group& g, double rate_hz) {
  if (!(rate_hz >= kMinRateHz && rate_hz <= kMaxRateHz))
    throw io::IoError(g.where("rate_hz " + std::to_string(rate_hz) + " is outside [" + std::to_string(kMinRateHz) + ", " +
                          std::to_string(kMaxRateHz) + "] Hz"));
  return rate_hz;
}

Motion read_motion_group(const h5::Group& g) {
  Motion m;
  m.name = g.attr_string("name");
  m.rate_hz = checked_rate(g, g.attr_double("rate_hz"));
  std::vector<Role> roles;
  for (const std::string& r : g.read_strings("roles")) {
    const auto role = parse_role(r);
    if (!role) throw io::IoError(g.where("unknown role '" + r + "'"));
    roles.push_back(*role);
  }
  // Shapes are checked against the roles and the limits before anything is read.
  const std::vector<std::size_t> shape = g.open_dataset("positions").shape();
  if (shape.size() != 3 || shape[1] != roles.size() || shape[2] != 3)
    throw io::IoError(g.where("positions must be frames × " + std::to_string(roles.size()) + " × 3"));
  if (shape[0] > static_cast<std::size_t>(kMaxStoredFrames))
    throw io::IoError(g.where("positions declare " + std::to_string(shape[0]) + " frames, more than the limit of " +
                          std::to_string(kMaxStoredFrames)));
  if (g.has("angles")) {
    const std::vector<std::size_t> a = g.open_dataset("angles").shape();
    if (a.size() != 2 || a[0] != shape[0] || a[1] > static_cast<std::size_t>(kMaxDofs))
      throw io::IoError(g.where("angles must be frames × dofs (" + std::to_string(shape[0]) + " × at most " +
                            std::to_string(kMaxDofs) + ")"));
  }
  const h5::Array<double> pos = g.read_doubles("positions");
  const int frames = static_cast<int>(pos.shape[0]);
  m.resize(frames, roles);
  if (!pos.data.empty()) std::copy(pos.data.begin(), pos.data.end(), m.positions.data());
  if (g.has("angles")) {
    const h5::Array<double> ang = g.read_doubles("angles");
    if (ang.shape.size() != 2 || ang.shape[0] != static_cast<size_t>(frames))
      throw io::IoError(g.where("angles must be frames × dofs"));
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
  if (e.size() != 3) throw io::IoError(g.where("end_offset must have 3 entries"));
  c.end_offset = {e[0], e[1], e[2]};
  return c;
}

const char* const kFixedCell[] = {"model", "ik", "searcher", "training_set", "seed", "role",
                                  "scheme", "fold", "source_run", "sources", "weights"};

/// "a;b;c" → {"a", "b", "c"} (the cell's list attributes).
std::vector<std::string> split_list(const std::string& s) {
  std::vector<std::string> out;
  if (s.empty()) return out;
  std::size_t start = 0;
  for (;;) {
    const std::size_t end = s.find(';', start);
    out.push_back(s.substr(start, end == std::string::npos ? std::string::npos : end - start));
    if (end == std::string::npos) return out;
    start = end + 1;
  }
}

CellCoordinates read_cell(const h5::Group& run) {
  const h5::Group g = run.open_group("cell");
  CellCoordinates c;
  c.model = g.attr_string("model");
  c.ik = g.attr_string("ik");
  c.searcher = g.attr_string("searcher");
  c.training_set = g.attr_string("training_set");
  c.seed = g.attr_uint("seed");
  if (g.has_attr("role")) {
    const std::string role = g.attr_string("role");
    const auto r = parse_run_role(role);
    if (!r) throw io::IoError(g.where("role '" + role + "' is neither fit, fold nor transfer"));
    c.role = *r;
  }
  TransferSource& t = c.transfer;
  if (g.has_attr("scheme")) t.scheme = g.attr_string("scheme");
  if (g.has_attr("fold")) t.fold = g.attr_string("fold");
  if (g.has_attr("source_run")) t.source_run = g.attr_string("source_run");
  if (g.has_attr("sources")) t.sources = split_list(g.attr_string("sources"));
  if (g.has_attr("weights"))
    for (const std::string& w : split_list(g.attr_string("weights"))) {
      char* end = nullptr;
      const double v = std::strtod(w.c_str(), &end);
      if (w.empty() || *end != '\0' || !std::isfinite(v)) throw io::IoError(g.where("weights: '" + w + "' is not a number"));
      t.weights.push_back(v);
    }
  if (t.sources.empty() && !t.source_run.empty() && c.role == RunRole::Transfer) {
    t.sources = {t.source_run};  // a single source is stored as source_run alone
    t.weights = {1.0};
  }
  if (t.sources.size() != t.weights.size()) throw io::IoError(g.where("sources and weights differ in length"));
  for (const std::string& k : g.attr_names())
    if (std::find(std::begin(kFixedCell), std::end(kFixedCell), k) == std::end(kFixedCell))
      c.extra[k] = g.attr_string(k);
  return c;
}

RunStatus parse_status(const h5::Group& g) {
  const std::string s = g.attr_string("status");
  if (s == "ok") return RunStatus::Ok;
  if (s == "failed") return RunStatus::Failed;
  throw io::IoError(g.where("status '" + s + "' is neither 'ok' nor 'failed'"));
}

/// Writes every value as an attribute of `g`, typed as the field is (core/options.hpp).
void write_options(const h5::Group& g, const OptionValues& values) {
  for (const auto& [name, value] : values) {
    if (const double* d = std::get_if<double>(&value)) g.set_attr(name, *d);
    else if (const std::int64_t* n = std::get_if<std::int64_t>(&value)) g.set_attr(name, *n);
    else if (const bool* b = std::get_if<bool>(&value)) g.set_attr(name, *b);
    else g.set_attr(name, std::get<std::string>(value));
  }
}

/// Reads the described fields of T from the attributes of `g`; each must be there except those in
/// `optional` (which keep their defaults when absent).
template <class T>
T read_options(const h5::Group& g, std::initializer_list<std::string_view> optional = {}) {
  OptionValues values;
  for (const OptionSpec& spec : option_specs<T>()) {
    if (!g.has_attr(spec.name) && std::find(optional.begin(), optional.end(), spec.name) != optional.end()) continue;
    switch (spec.type) {
      case OptionType::Real: values[spec.name] = g.attr_double(spec.name); break;
      case OptionType::Integer: values[spec.name] = g.attr_int(spec.name); break;
      case OptionType::Boolean: values[spec.name] = g.attr_bool(spec.name); break;
      case OptionType::Choice: values[spec.name] = g.attr_string(spec.name); break;
    }
  }
  T o;
  if (const std::string e = assign_options(o, values); !e.empty()) throw io::IoError(g.where(e));
  return o;
}

}  // namespace

void write_run(const h5::Group& runs, const RunRecord& run, const h5::DatasetOptions& o) {
  if (const std::string e = validate(run); !e.empty()) throw io::IoError(runs.where(e));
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
  g.set_attr("host", run.host);
  if (!run.cpu.empty()) g.set_attr("cpu", run.cpu);
  g.set_attr("rank", static_cast<std::int64_t>(run.rank));
  g.set_attr("evaluation", run.evaluation);
  if (run.evaluation == "batched") {
    g.set_attr("simd_isa", run.simd_isa);
    g.set_attr("batch_lanes", static_cast<std::int64_t>(run.batch_lanes));
    g.set_attr("search_distance_m", run.search_distance);
  }
  g.set_attr("warm_start", run.warm_start);
  if (!run.fingerprint.empty()) {
    g.set_attr("fingerprint_settings", run.fingerprint.settings);
    g.set_attr("fingerprint_data", run.fingerprint.data);
  }
  if (run.speed_weight != 0) {
    g.set_attr("speed_weight_s", run.speed_weight);
    g.set_attr("objective_m", run.objective);
    g.set_attr("speed_error_m_s", run.speed_error);
  }

  const h5::Group cell = g.create_group("cell");
  cell.set_attr("model", run.cell.model);
  cell.set_attr("ik", run.cell.ik);
  cell.set_attr("searcher", run.cell.searcher);
  cell.set_attr("training_set", run.cell.training_set);
  cell.set_attr("seed", run.cell.seed);
  // Typed coordinates as text attributes (an ordinary fit writes none of them).
  const TransferSource& t = run.cell.transfer;
  if (run.cell.role != RunRole::Fit) cell.set_attr("role", std::string(run_role_name(run.cell.role)));
  if (!t.scheme.empty()) cell.set_attr("scheme", t.scheme);
  if (!t.fold.empty()) cell.set_attr("fold", t.fold);
  if (!t.source_run.empty()) cell.set_attr("source_run", t.source_run);
  if (t.sources.size() > 1) {
    std::string ids, weights;
    for (std::size_t i = 0; i < t.sources.size(); ++i) {
      ids += (i ? ";" : "") + t.sources[i];
      weights += (i ? ";" : "") + exact_number(t.weights[i]);
    }
    cell.set_attr("sources", ids);
    cell.set_attr("weights", weights);
  }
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
  write_options(ik, option_values(run.ik_options));

  const h5::Group c = g.create_group("controller");
  // Format 2: every synthesis has its own rate (syntheses/<k>/rate_hz), so the shared options
  // leave it out.
  OptionValues controller = option_values(run.controller);
  controller.erase("rate_hz");
  write_options(c, controller);

  const h5::Group ss = g.create_group("syntheses");
  ss.set_attr("count", static_cast<std::int64_t>(run.syntheses.size()));
  for (size_t i = 0; i < run.syntheses.size(); ++i) {
    const SynthesisRecord& s = run.syntheses[i];
    const h5::Group sg = ss.create_group(std::to_string(i));
    sg.set_attr("motion_id", s.motion_id);
    sg.set_attr("frames", s.frames);
    sg.set_attr("rate_hz", s.rate_hz);
    sg.set_attr("dt_s", 1.0 / s.rate_hz);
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
    if (s.model_tables) {
      // M (rows × cols, row-major) and φ (T × rows: one row per time t_j = j·dt).
      const ModelTables& tables = *s.model_tables;
      const h5::Group mt = sg.create_group("model_tables");
      mt.set_attr("dt_s", tables.dt);
      const Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor> gains = tables.gains;
      units(mt.write_doubles("gains", gains.data(), {static_cast<size_t>(gains.rows()), static_cast<size_t>(gains.cols())}),
            "1");
      units(mt.write_doubles("phi", tables.phi.data(), {static_cast<size_t>(tables.phi.cols()), static_cast<size_t>(tables.phi.rows())}, o),
            "1");
    }
  }
}

namespace {
/// A run's run_id attribute, which must name its group (a renamed or edited group is refused).
std::string checked_run_id(const h5::Group& g, const std::string& group_name) {
  const std::string id = g.attr_string("run_id");
  if (id != group_name)
    throw io::IoError(g.where("run_id '" + id + "' disagrees with its group's name '" + group_name + "'"));
  return id;
}
}  // namespace

Fingerprint read_fingerprint(const h5::Group& g) {
  if (!g.has_attr("fingerprint_settings") && !g.has_attr("fingerprint_data")) return {};
  Fingerprint f{g.attr_string("fingerprint_settings"), g.attr_string("fingerprint_data")};
  if (!valid_fingerprint(f.text()))
    throw io::IoError(g.where("fingerprint_settings, fingerprint_data: two SHA-256 digests (64 lowercase hex digits) expected"));
  return f;
}

Fingerprint read_run_fingerprint(const h5::Group& runs, const std::string& id) {
  return read_fingerprint(runs.open_group(id));
}

RunRecord read_run(const h5::Group& runs, const std::string& id) {
  const h5::Group g = runs.open_group(id);
  RunRecord run;
  run.run_id = checked_run_id(g, id);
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
    throw io::IoError(h.where("history datasets differ in length"));
  run.history.resize(n);
  for (size_t i = 0; i < n; ++i)
    run.history[i] = {generation[i], evaluations[i], best[i], mean[i], worst[i], acceptance[i], step[i]};

  run.ik_options = read_options<IkOptions>(g.open_group("ik"));
  run.controller = read_options<ControllerOptions>(g.open_group("controller"), {"rate_hz"});
  if (g.has_attr("host")) run.host = g.attr_string("host");
  if (g.has_attr("cpu")) run.cpu = g.attr_string("cpu");
  if (g.has_attr("rank")) run.rank = to_int(g.attr_int("rank"), g, "rank");
  if (g.has_attr("evaluation")) run.evaluation = g.attr_string("evaluation");
  if (run.evaluation != "scalar" && run.evaluation != "batched")
    throw io::IoError(g.where("evaluation: '" + run.evaluation + "': must be scalar or batched"));
  if (run.evaluation == "batched") {
    run.simd_isa = g.attr_string("simd_isa");
    run.batch_lanes = to_int(g.attr_int("batch_lanes"), g, "batch_lanes");
    run.search_distance = g.attr_double("search_distance_m");
  }
  if (g.has_attr("warm_start")) run.warm_start = g.attr_string("warm_start");
  run.fingerprint = read_fingerprint(g);
  if (g.has_attr("speed_weight_s")) {
    run.speed_weight = g.attr_double("speed_weight_s");
    run.objective = g.attr_double("objective_m");
    run.speed_error = g.attr_double("speed_error_m_s");
  }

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
    if (points.size() != begins.size()) throw io::IoError(sg.where("targets and begin_frames differ in length"));
    for (size_t k = 0; k < points.size(); ++k)
      s.task.targets.push_back({points[k], to_int(begins[k], sg, "begin frame")});
    s.chain = read_chain_group(sg.open_group("chain"));
    s.motion = read_motion_group(sg.open_group("motion"));
    // Format 1 has no rate per synthesis; its stored motion was synthesised at the right one.
    s.rate_hz = sg.has_attr("rate_hz") ? checked_rate(sg, sg.attr_double("rate_hz")) : s.motion.rate_hz;
    if (sg.has_group("model_tables")) {
      const h5::Group mt = sg.open_group("model_tables");
      ModelTables t;
      t.dt = mt.attr_double("dt_s");
      const h5::Array<double> gains = mt.read_doubles("gains");
      const h5::Array<double> phi = mt.read_doubles("phi");
      if (gains.shape.size() != 2 || phi.shape.size() != 2)
        throw io::IoError(mt.where("gains and phi must be two-dimensional"));
      t.gains = Eigen::Map<const Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor>>(
          gains.data.data(), static_cast<Eigen::Index>(gains.shape[0]), static_cast<Eigen::Index>(gains.shape[1]));
      t.phi = Eigen::Map<const Eigen::MatrixXd>(phi.data.data(), static_cast<Eigen::Index>(phi.shape[1]),
                                                static_cast<Eigen::Index>(phi.shape[0]));
      if (const std::string e = t.validate(static_cast<int>(s.theta0.size())); !e.empty())
        throw io::IoError(mt.where(e));
      s.model_tables = std::move(t);
    }
    run.syntheses.push_back(std::move(s));
  }
  return run;
}

RunSummary read_run_summary(const h5::Group& runs, const std::string& id) {
  const h5::Group g = runs.open_group(id);
  RunSummary s;
  s.run_id = checked_run_id(g, id);
  s.cell = read_cell(g);
  s.status = parse_status(g);
  s.message = g.attr_string("message");
  s.stop_reason = g.attr_string("stop_reason");
  s.best_distance = g.attr_double("best_distance_m");
  s.wall_time_s = g.attr_double("wall_time_s");
  s.evaluations = g.attr_int("evaluations");
  s.best_parameters = to_eigen(g.read_doubles("best_parameters").data);
  s.parameter_names = g.read_strings("parameter_names");
  if (g.has_attr("host")) s.host = g.attr_string("host");
  if (g.has_attr("cpu")) s.cpu = g.attr_string("cpu");
  if (g.has_attr("rank")) s.rank = to_int(g.attr_int("rank"), g, "rank");
  if (g.has_attr("evaluation")) s.evaluation = g.attr_string("evaluation");
  if (g.has_attr("warm_start")) s.warm_start = g.attr_string("warm_start");
  if (g.has_attr("speed_weight_s")) s.speed_weight = g.attr_double("speed_weight_s");
  s.source = g.file_name();
  return s;
}

void write_motion(const h5::Group& motions, const ReferenceMotion& motion, const h5::DatasetOptions& o) {
  if (const std::string e = validate_id(motion.id); !e.empty()) throw io::IoError(motions.where("motion " + e));
  if (const std::string e = motion.motion.validate(); !e.empty())
    throw io::IoError(motions.where("motion '" + motion.id + "': " + e));
  write_motion_group(motions.create_group(motion.id), motion.motion, o);
}

ReferenceMotion read_motion(const h5::Group& motions, const std::string& id) {
  return {id, read_motion_group(motions.open_group(id))};
}

}  // namespace synergy::archive
