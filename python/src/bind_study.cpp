// Fits, studies and archives: the study layer (study/fit.hpp, study/sweep.hpp) and the archive
// reader, with the GIL released while C++ works and Ctrl-C honoured.
#include "common.hpp"

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <memory>
#include <sstream>
#include <string>
#include <vector>

#include <pybind11/stl.h>

#include <synergy/core/arguments.hpp>
#include <synergy/core/errors.hpp>
#include <synergy/core/validation.hpp>
#include <synergy/core/synergy_model.hpp>
#include <synergy/archive/archive.hpp>
#include <synergy/io/data_root.hpp>
#include <synergy/search/engine.hpp>
#include <synergy/search/searcher.hpp>
#include <synergy/study/config.hpp>
#include <synergy/study/fit.hpp>
#include <synergy/study/replay.hpp>
#include <synergy/study/recovery.hpp>
#include <synergy/study/report.hpp>
#include <synergy/study/sweep.hpp>

namespace synergy::python {

namespace {

namespace fs = std::filesystem;

py::dict progress_dict(const study::SweepProgress& p) {
  py::dict d;
  d["total"] = p.total;
  d["skipped"] = p.skipped;
  d["done"] = p.done;
  d["failed"] = p.failed;
  d["seconds"] = p.seconds;
  d["best_distance"] = p.best_distance;
  d["work_todo"] = p.work_todo;
  d["work_done"] = p.work_done;
  return d;
}

/// The progress callback of a sweep: called with the GIL held; an exception it raises stops the
/// work (and is raised by the call that started it).
struct ProgressRelay {
  py::object callback;
  search::StopFlag* stop = nullptr;
  std::shared_ptr<std::exception_ptr> error = std::make_shared<std::exception_ptr>();
  std::function<void(const study::SweepProgress&)> function() const {
    if (callback.is_none()) return {};
    return [cb = callback, stop = stop, error = error](const study::SweepProgress& p) {
      py::gil_scoped_acquire gil;
      if (*error) return;
      try {
        cb(progress_dict(p));
      } catch (...) {
        *error = std::current_exception();
        stop->store(true);
      }
    };
  }
};

py::dict history_dict(const std::vector<archive::GenerationRecord>& h) {
  const auto n = static_cast<py::ssize_t>(h.size());
  py::array_t<std::int64_t> generation(n), evaluations(n);
  py::array_t<double> best(n), mean(n), worst(n), acceptance(n), step(n);
  for (py::ssize_t i = 0; i < n; ++i) {
    const archive::GenerationRecord& g = h[static_cast<size_t>(i)];
    generation.mutable_at(i) = g.generation;
    evaluations.mutable_at(i) = g.evaluations;
    best.mutable_at(i) = g.best;
    mean.mutable_at(i) = g.mean;
    worst.mutable_at(i) = g.worst;
    acceptance.mutable_at(i) = g.acceptance_rate;
    step.mutable_at(i) = g.step_size;
  }
  py::dict d;
  d["generation"] = generation;
  d["evaluations"] = evaluations;
  d["best"] = best;
  d["mean"] = mean;
  d["worst"] = worst;
  d["acceptance_rate"] = acceptance;
  d["step_size"] = step;
  return d;
}

py::dict synthesis_dict(const archive::SynthesisRecord& s) {
  py::dict d;
  d["motion_id"] = s.motion_id;
  d["frames"] = s.frames;
  d["rate_hz"] = s.rate_hz;
  d["distance"] = s.distance;
  d["stop_reason"] = s.stop_reason;
  d["held_from_frame"] = s.held_from_frame;
  d["final_error"] = s.final_error;
  d["theta0"] = to_numpy(s.theta0);
  py::array_t<double> targets({static_cast<py::ssize_t>(s.task.targets.size()), py::ssize_t{3}});
  std::vector<int> begins;
  for (size_t k = 0; k < s.task.targets.size(); ++k) {
    for (int c = 0; c < 3; ++c) targets.mutable_at(static_cast<py::ssize_t>(k), c) = s.task.targets[k].target[c];
    begins.push_back(s.task.targets[k].begin_frame);
  }
  d["targets"] = targets;
  d["begin_frames"] = begins;
  d["chain"] = std::make_shared<Chain>(archive::rebuild_chain(s.chain));
  d["motion"] = motion_object(s.motion);
  if (s.model_tables) {
    py::dict t;
    t["dt"] = s.model_tables->dt;
    const Eigen::MatrixXd g = s.model_tables->gains;
    py::array_t<double> gains({g.rows(), g.cols()});
    for (Eigen::Index i = 0; i < g.rows(); ++i)
      for (Eigen::Index j = 0; j < g.cols(); ++j) gains.mutable_at(i, j) = g(i, j);
    const Eigen::MatrixXd& p = s.model_tables->phi;
    py::array_t<double> phi({p.cols(), p.rows()});  // (T, rows), as the model returned it
    std::copy(p.data(), p.data() + p.size(), phi.mutable_data());
    t["gains"] = gains;
    t["phi"] = phi;
    d["model_tables"] = t;
  } else {
    d["model_tables"] = py::none();
  }
  return d;
}

py::dict run_dict(const archive::RunRecord& r) {
  py::dict d;
  d["run_id"] = r.run_id;
  d["model"] = r.model;
  d["ik"] = r.ik;
  d["searcher"] = r.cell.searcher;
  d["training_set"] = r.cell.training_set;
  d["seed"] = r.cell.seed;
  d["role"] = std::string(archive::run_role_name(r.cell.role));
  d["status"] = std::string(archive::run_status_name(r.status));
  d["message"] = r.message;
  d["stop_reason"] = r.stop_reason;
  d["distance"] = r.best_distance;
  d["parameters"] = to_numpy(r.best_parameters);
  d["parameter_names"] = r.parameter_names;
  d["parameter_lower"] = to_numpy(r.parameter_lower);
  d["parameter_upper"] = to_numpy(r.parameter_upper);
  d["evaluations"] = r.evaluations;
  d["seconds"] = r.wall_time_s;
  d["host"] = r.host;
  d["evaluation"] = r.evaluation;
  d["simd_isa"] = r.simd_isa;
  d["batch_lanes"] = r.batch_lanes;
  d["search_distance"] = r.search_distance;
  d["warm_start"] = r.warm_start;
  d["speed_weight"] = r.speed_weight;
  d["objective"] = r.objective;
  d["speed_error"] = r.speed_error;
  d["extra"] = r.cell.extra;
  d["history"] = history_dict(r.history);
  py::list syntheses;
  for (const archive::SynthesisRecord& s : r.syntheses) syntheses.append(synthesis_dict(s));
  d["syntheses"] = syntheses;
  return d;
}

/// The archive, read through archive::ArchiveReader (one reader per object; not shared across threads).
class Archive {
 public:
  explicit Archive(std::string path) : path_(std::move(path)), reader_(std::make_unique<archive::ArchiveReader>(path_)) {}
  const std::string& path() const { return path_; }
  std::vector<std::string> run_ids() const { return reader_->run_ids(); }
  std::vector<std::string> motion_ids() const { return reader_->motion_ids(); }
  /// One column per field of `synergy archive list --json` (its cell flattened, with the cell's
  /// other coordinates as text), the sweep axes, where each run was computed, and params_<name> per model parameter (NaN where a run's model
  /// has no such parameter), in order of first appearance.
  py::dict summaries() const {
    std::vector<std::string> id, training_set, role, status, stop, message, warm, evaluation, host, cpu, source;
    std::vector<double> dist, seconds;
    std::vector<std::int64_t> evaluations;
    std::vector<int> rank;
    const auto& axes = study::sweep_axes();
    std::vector<py::list> axis_columns(axes.size());  // one column per sweep axis, typed by its kind
    std::vector<std::string> param_names;              // every parameter name, first appearance first
    std::vector<std::vector<double>> param_columns;
    std::vector<std::string> extra_names;              // the cell's other coordinates (subject, target, …)
    std::vector<py::list> extra_columns;               // their text, None where a run has none
    const std::vector<std::string> ids = reader_->run_ids();
    for (std::size_t row = 0; row < ids.size(); ++row) {
      const archive::RunSummary s = reader_->summary(ids[row]);
      id.push_back(s.run_id), training_set.push_back(s.cell.training_set);
      role.emplace_back(archive::run_role_name(s.cell.role)), status.emplace_back(archive::run_status_name(s.status));
      stop.push_back(s.stop_reason), message.push_back(s.message);
      dist.push_back(s.best_distance), seconds.push_back(s.wall_time_s), evaluations.push_back(s.evaluations);
      warm.push_back(s.warm_start), evaluation.push_back(s.evaluation), source.push_back(s.source);
      host.push_back(s.host), cpu.push_back(s.cpu), rank.push_back(s.rank);
      for (size_t a = 0; a < axes.size(); ++a) {
        const std::string v = study::archived_value(axes[a], s);
        switch (axes[a].kind) {
          case study::AxisKind::Names: axis_columns[a].append(v); break;
          case study::AxisKind::Integers: axis_columns[a].append(py::int_(py::str(v))); break;
          case study::AxisKind::Reals: axis_columns[a].append(std::stod(v)); break;
        }
      }
      for (const auto& [key, value] : s.cell.extra) {
        if (std::any_of(axes.begin(), axes.end(), [&](const study::SweepAxis& a) { return a.attribute == key; }))
          continue;  // a sweep axis: its typed column above
        const auto at = std::find(extra_names.begin(), extra_names.end(), key);
        if (at == extra_names.end()) {
          extra_names.push_back(key);
          extra_columns.emplace_back();
          for (std::size_t r = 0; r < row; ++r) extra_columns.back().append(py::none());
        }
        extra_columns[static_cast<std::size_t>(std::find(extra_names.begin(), extra_names.end(), key) -
                                               extra_names.begin())]
            .append(value);
      }
      for (py::list& c : extra_columns)
        if (c.size() == row) c.append(py::none());
      const auto n = std::min(s.parameter_names.size(), static_cast<std::size_t>(s.best_parameters.size()));
      for (std::size_t k = 0; k < n; ++k) {
        const auto at = std::find(param_names.begin(), param_names.end(), s.parameter_names[k]);
        std::size_t c = static_cast<std::size_t>(at - param_names.begin());
        if (at == param_names.end()) {
          param_names.push_back(s.parameter_names[k]);
          param_columns.emplace_back(ids.size(), std::nan(""));
        }
        param_columns[c][row] = s.best_parameters[static_cast<Eigen::Index>(k)];
      }
    }
    py::dict d;
    d["run_id"] = id;
    for (size_t a = 0; a < axes.size(); ++a) d[py::str(axes[a].attribute)] = axis_columns[a];
    d["training_set"] = training_set, d["role"] = role, d["status"] = status, d["best_distance_m"] = dist;
    d["evaluations"] = evaluations, d["wall_time_s"] = seconds, d["stop_reason"] = stop, d["message"] = message;
    d["warm_start"] = warm, d["evaluation"] = evaluation, d["host"] = host, d["cpu"] = cpu, d["rank"] = rank;
    d["source"] = source;
    for (std::size_t c = 0; c < extra_names.size(); ++c)
      if (!d.contains(extra_names[c])) d[py::str(extra_names[c])] = extra_columns[c];
    for (std::size_t c = 0; c < param_names.size(); ++c) d[py::str("params_" + param_names[c])] = param_columns[c];
    return d;
  }
  py::dict run(const std::string& id) const { return run_dict(reader_->run(id)); }
  py::object motion(const std::string& id) const { return motion_object(reader_->motion(id).motion); }
  py::dict provenance() const {
    const archive::Provenance& p = reader_->provenance();
    py::dict d;
    d["format_version"] = p.format_version;
    d["program_version"] = p.program_version;
    d["git_commit"] = p.git_commit;
    d["git_dirty"] = p.git_dirty;
    d["hdf5_version"] = p.hdf5_version;
    d["host"] = p.host;
    d["start_time"] = p.start_time;
    d["end_time"] = p.end_time;
    d["study_file"] = p.study_file;
    d["resolved_config"] = p.resolved_config;
    d["master_seed"] = p.master_seed;
    d["ranks"] = p.ranks;
    d["hosts"] = p.hosts;
    d["data_root"] = p.data_root;
    d["data_root_origin"] = p.data_root_origin;
    std::vector<std::string> cpus;  // every CPU model a run records, sorted
    for (const std::string& id : reader_->run_ids()) {
      const std::string c = reader_->summary(id).cpu;
      if (!c.empty() && std::find(cpus.begin(), cpus.end(), c) == cpus.end()) cpus.push_back(c);
    }
    std::sort(cpus.begin(), cpus.end());
    d["cpus"] = cpus;
    py::list captures;
    for (const io::FileDigest& f : p.captures) {
      py::dict c;
      c["path"] = f.path, c["sha256"] = f.sha256, c["bytes"] = f.bytes;
      captures.append(c);
    }
    d["captures"] = captures;
    return d;
  }
  py::dict replay(const std::string& id) const {
    const archive::RunRecord run = reader_->run(id);
    std::vector<archive::ReferenceMotion> captured;
    for (const archive::SynthesisRecord& s : run.syntheses)
      if (reader_->has_motion(s.motion_id)) captured.push_back(reader_->motion(s.motion_id));
    study::ReplayResult r;
    {
      py::gil_scoped_release release;
      r = study::replay_run(run, [&captured](const std::string& m) -> const Motion* {
        for (const archive::ReferenceMotion& c : captured)
          if (c.id == m) return &c.motion;
        return nullptr;
      });
    }
    py::dict d;
    d["run_id"] = r.run_id;
    d["bit_identical"] = r.bit_identical;
    d["max_position_diff"] = r.max_position_diff;
    d["max_angle_diff"] = r.max_angle_diff;
    py::list ss;
    for (const study::SynthesisReplay& s : r.syntheses) {
      py::dict e;
      e["motion_id"] = s.motion_id;
      e["frames"] = s.frames;
      e["stored_frames"] = s.stored_frames;
      e["bit_identical"] = s.bit_identical;
      e["max_position_diff"] = s.max_position_diff;
      e["stored_distance"] = s.stored_distance;
      e["distance"] = s.distance;
      ss.append(e);
    }
    d["syntheses"] = ss;
    return d;
  }
  /// `synergy report --json`'s text (study::write_report_json), which Python turns into tables.
  std::string report_json(const std::string& versus) const {
    std::vector<archive::RunSummary> runs;
    for (const std::string& id : reader_->run_ids()) runs.push_back(reader_->summary(id));
    std::ostringstream out;
    study::Report rep = study::build_report(runs, versus);
    for (std::string& w : study::recorded_budget_warnings(*reader_, runs)) rep.warnings.push_back(std::move(w));
    study::write_report_json(out, rep);
    return out.str();
  }


 private:
  std::string path_;
  std::unique_ptr<archive::ArchiveReader> reader_;
};

/// A keyword argument checked against its description (core/arguments.hpp, the [fit] settings):
/// an int, an integral float where an integer is meant, or a finite number, within the range; the
/// value as Python's int or float. Refuses bool and every other type with InputError.
py::object checked_argument(const std::string& name, const py::handle& value) {
  static const std::vector<OptionSpec> run = option_specs<RunArguments>();
  static const std::vector<OptionSpec> fit = option_specs<study::StudyConfig>();
  const OptionSpec* spec = find_option_spec(run, name);
  if (!spec) spec = find_option_spec(fit, name);
  if (!spec) throw InternalError("_check_argument: no description of '" + name + "'");
  const bool integer = spec->type == OptionType::Integer;
  const std::string expected = integer ? "an integer" : "a number";
  if (py::isinstance<py::bool_>(value) || !(PyIndex_Check(value.ptr()) || PyFloat_Check(value.ptr())))
    throw InputError(name + ": expected " + expected + ", got " + value.get_type().attr("__name__").cast<std::string>());
  double x = 0;
  if (PyIndex_Check(value.ptr())) {
    const py::int_ i = py::reinterpret_steal<py::int_>(PyNumber_Index(value.ptr()));
    int overflow = 0;
    const long long n = PyLong_AsLongLongAndOverflow(i.ptr(), &overflow);
    if (overflow) throw InputError(name + ": " + py::str(i.ptr()).cast<std::string>() + ": must be " + spec->range.text());
    if (const std::string e = check_argument_value(*spec, static_cast<double>(n), name); !e.empty())
      throw InputError(e);
    if (integer) return py::int_(n);
    x = static_cast<double>(n);
  } else {
    x = value.cast<double>();
    if (const std::string e = check_argument_value(*spec, x, name); !e.empty()) throw InputError(e);
    if (integer && std::fabs(x) >= 9.2e18) throw InputError(name + ": " + exact_number(x) + ": must be " + spec->range.text());
    if (integer) return py::int_(static_cast<long long>(x));
  }
  return py::float_(x);
}

/// run_study's overrides, as synergy sweep's --out, --budget and --limit apply them (0: the study's own).
void apply_overrides(study::StudyConfig& study, const std::string& out, std::int64_t budget, int limit) {
  if (!out.empty()) study.output = fs::absolute(out).lexically_normal().string();
  std::string overrides;
  if (budget > 0) {
    study.budget = budget;
    overrides += " budget " + std::to_string(budget);
  }
  if (limit > 0) {
    for (study::MotionSource& s : study.sources) s.select.limit = limit;
    overrides += " limit " + std::to_string(limit);
  }
  if (!overrides.empty()) study.overrides.push_back("Python overrides:" + overrides);
}

study::SweepResult run_study_config(study::StudyConfig& study, bool resume, int threads, const py::object& progress,
                                    double interval) {
  search::StopFlag stop{false};
  ProgressRelay relay{progress, &stop};
  study::SweepOptions opt;
  opt.threads = threads;
  opt.resume = resume;
  opt.stop = &stop;
  opt.progress = relay.function();
  opt.progress_interval = interval;
  study::SweepResult result;
  try {
    result = run_interruptible(stop, [&] {
      const auto groups = study::resolve_training_groups(study);
      const study::StudyPlan plan = study::plan_study(study, groups);
      return study::run_study(study, plan, opt);
    });
  } catch (const search::Stopped&) {
    if (*relay.error) std::rethrow_exception(*relay.error);
    throw;
  }
  if (*relay.error) std::rethrow_exception(*relay.error);
  return result;
}

py::dict sweep_result_dict(const study::StudyConfig& study, const study::SweepResult& r) {
  py::dict d = progress_dict(r.progress);
  d["archive"] = study.output;
  d["archive_seconds"] = r.archive_seconds;
  return d;
}

}  // namespace

void bind_study(py::module_& m) {
  m.def("_check_argument", &checked_argument, py::arg("name"), py::arg("value"),
        "A keyword argument checked against its description (docs/options.md); raises InputError.");
  m.def("searcher_names", &search::searcher_names, "Registered searchers (anneal, cmaes, de, xnes, pagmo_sa, …)");

  m.def(
      "_fit",
      [](const std::vector<std::string>& files, const std::vector<std::shared_ptr<Motion>>& loaded,
         const std::string& model, const std::string& ik, const py::object& ik_options, const std::string& searcher,
         const py::object& searcher_options, std::uint64_t seed, std::int64_t budget, int population,
         const std::string& evaluation, int threads, const py::object& chain, const py::object& targets, const py::object& theta0, bool left,
         const std::vector<std::string>& subjects, const std::vector<int>& tasks, const std::vector<int>& repetitions,
         const std::vector<int>& motion_ids, const std::vector<std::string>& kinds,
         const std::vector<std::string>& to, int limit, const std::string& archive, const py::object& progress) {
        if (threads < 0) throw InputError("threads: " + std::to_string(threads) + ": must be >= 0 (0 = all cores)");
        study::FitRequest r;
        r.motions = files;
        if (!loaded.empty()) {
          auto v = std::make_shared<std::vector<Motion>>();
          for (const auto& p : loaded) v->push_back(*p);
          r.loaded = std::move(v);
        }
        r.model = model;
        r.ik = ik;
        if (!ik_options.is_none()) {
          if (const std::string e = assign_options(r.ik_options, option_dict(ik_options, "ik_options")); !e.empty())
            throw InputError("ik_options." + e);
        }
        r.searcher = searcher;
        if (!searcher_options.is_none()) r.searcher_options[searcher] = option_dict(searcher_options, "searcher_options");
        r.seed = seed;
        r.budget = budget;
        r.population = population;
        const auto parsed = search::parse_evaluation(evaluation);
        if (!parsed) throw InputError("evaluation: '" + evaluation + "': must be batched or scalar");
        r.evaluation = *parsed;
        if (!chain.is_none()) r.chain = std::make_shared<const Chain>(chain.cast<const Chain&>());
        if (!targets.is_none()) r.targets = targets_from(targets);
        if (!theta0.is_none()) {
          const auto q = theta0.cast<std::vector<double>>();
          r.theta0 = Eigen::Map<const Eigen::VectorXd>(q.data(), static_cast<Eigen::Index>(q.size()));
        }
        r.left_arm = left;
        r.select.subjects = subjects;
        r.select.tasks = tasks;
        r.select.repetitions = repetitions;
        r.select.motion_ids = motion_ids;
        r.select.kinds = kinds;
        r.select.targets = to;
        r.select.limit = limit;
        r.archive = archive;
        r.command = "synergy.fit (Python)";
        search::StopFlag stop{false};
        ProgressRelay relay{progress, &stop};
        study::SweepOptions opt;
        opt.threads = threads;
        opt.stop = &stop;
        opt.progress = relay.function();
        study::FitOutcome out;
        try {
          out = run_interruptible(stop, [&] { return study::run_fit(r, opt); });
        } catch (const search::Stopped&) {
          if (*relay.error) std::rethrow_exception(*relay.error);
          throw;
        }
        py::dict d = run_dict(out.record);
        d["threads"] = search::Engine(threads).threads();
        d["archive"] = out.archive;
        d["chain"] = std::make_shared<Chain>(*out.group.chain);
        py::list captured, ids;
        for (const study::TrainingMotion& tm : out.group.motions) {
          captured.append(motion_object(tm.captured));
          ids.append(tm.id);
        }
        d["captured"] = captured;
        d["motion_ids"] = ids;
        return d;
      },
      py::arg("files"), py::arg("loaded"), py::arg("model"), py::arg("ik"), py::arg("ik_options"),
      py::arg("searcher"), py::arg("searcher_options"), py::arg("seed"), py::arg("budget"), py::arg("population"),
      py::arg("evaluation"), py::arg("threads"), py::arg("chain"), py::arg("targets"), py::arg("theta0"), py::arg("left"),
      py::arg("subjects"), py::arg("tasks"), py::arg("repetitions"), py::arg("motion_ids"), py::arg("kinds"),
      py::arg("to"), py::arg("limit"), py::arg("archive"), py::arg("progress"),
      "The compiled fit behind synergy.fit (use that).");

  m.def(
      "_run_study_file",
      [](const std::string& path, const std::string& out, const std::string& data_root, bool resume, int threads,
         std::int64_t budget, int limit, const py::object& progress, double interval) {
        study::StudyConfig study = study::read_study(path, io::data_root_override(data_root, "data_root="));
        apply_overrides(study, out, budget, limit);
        const study::SweepResult r = run_study_config(study, resume, threads, progress, interval);
        return sweep_result_dict(study, r);
      },
      py::arg("path"), py::arg("out"), py::arg("data_root"), py::arg("resume"), py::arg("threads"), py::arg("budget"),
      py::arg("limit"), py::arg("progress"), py::arg("interval"), "The compiled study runner behind synergy.run_study (use that).");
  m.def(
      "_run_study_text",
      [](const std::string& text, const std::string& name, const std::string& base_dir, const std::string& out,
         const std::string& data_root, bool resume, int threads, std::int64_t budget, int limit,
         const py::object& progress, double interval) {
        // parse_study resolves relative paths against the study file's folder: name it there.
        const std::string file = (fs::absolute(base_dir) / name).lexically_normal().string();
        study::StudyConfig study = study::parse_study(text, file, io::data_root_override(data_root, "data_root="));
        apply_overrides(study, out, budget, limit);
        const study::SweepResult r = run_study_config(study, resume, threads, progress, interval);
        return sweep_result_dict(study, r);
      },
      py::arg("text"), py::arg("name"), py::arg("base_dir"), py::arg("out"), py::arg("data_root"), py::arg("resume"),
      py::arg("threads"), py::arg("budget"), py::arg("limit"), py::arg("progress"), py::arg("interval"),
      "The compiled study runner for a study given as TOML text (use synergy.run_study).");
  m.def(
      "_plan_study_text",
      [](const std::string& text, const std::string& name, const std::string& base_dir, const std::string& data_root) {
        const std::string file = (fs::absolute(base_dir) / name).lexically_normal().string();
        const study::StudyConfig study = study::parse_study(text, file, io::data_root_override(data_root, "data_root="));
        return study.resolved_toml();
      },
      py::arg("text"), py::arg("name"), py::arg("base_dir"), py::arg("data_root"),
      "Checks a study's TOML text and returns its resolved configuration (raises InputError with file:line).");

  py::class_<Archive>(m, "_Archive")
      .def(py::init<std::string>(), py::arg("path"))
      .def_property_readonly("path", &Archive::path)
      .def("run_ids", &Archive::run_ids)
      .def("motion_ids", &Archive::motion_ids)
      .def("summaries", &Archive::summaries)
      .def("run", &Archive::run, py::arg("run_id"))
      .def("motion", &Archive::motion, py::arg("motion_id"))
      .def("provenance", &Archive::provenance)
      .def("replay", &Archive::replay, py::arg("run_id"))
      .def("report_json", &Archive::report_json, py::arg("versus") = "SC");
}

}  // namespace synergy::python
