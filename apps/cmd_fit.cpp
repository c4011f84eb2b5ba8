// synergy fit: learn a synergy model's parameters from captured (or synthesised) motions with a
// searcher of search/ (the paper's meta-heuristic "anneal", or pagmo2's cmaes, de, xnes, pagmo_sa).
// Inputs: CSV written by `synergy synthesize` (joint angles of the synthesis chain included), HuG-MP
// trajectory CSVs (with the dataset's selection flags) and anything io::load_any_motion reads
// (BVH, ASF/AMC). Captured motions are retargeted onto the synthesis arm: lengths from the first
// motion, Θ0 per motion fitted to its first frame, positions moved into the chain's frame.
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <fstream>
#include <iostream>
#include <memory>
#include <numbers>
#include <optional>

#include "apps/cli_common.hpp"
#include <synergy/study/sweep.hpp>
#include <synergy/io/archive.hpp>
#include <synergy/io/json.hpp>
#include <synergy/core/synergy_model.hpp>
#include <synergy/io/hugmp.hpp>
#include <synergy/io/load_motion.hpp>
#include <synergy/io/motion_csv.hpp>
#include <synergy/prep/retarget.hpp>
#include <synergy/prep/segmentation.hpp>
#include <synergy/io/text_file.hpp>
#include <synergy/search/searcher.hpp>

namespace synergy::cli {
namespace {

struct FitArgs {
  ChainArgs chain;
  IkArgs ik;
  std::vector<std::string> motions;
  // HuG-MP selection (other formats ignore it).
  std::string subject, kind, to;
  int task = -1, repetition = -1, motion_id = -1;
  int limit = 0;
  std::vector<std::string> targets;
  std::string start;
  std::string model = "SC";
  std::string searcher = "anneal";
  std::uint64_t seed = 1;
  int threads = 0;
  std::int64_t budget = 20000;
  int population = 0;
  bool json = false;
  std::string archive;
};

std::string first_line(const std::string& path) {
  std::ifstream in(path);
  if (!in) throw io::IoError(io::where(path, 0, "cannot open"));
  std::string line;
  std::getline(in, line);
  return line;
}
bool is_synergy_csv(const std::string& path) { return first_line(path).rfind("frame,time_s", 0) == 0; }
bool is_hugmp_csv(const std::string& path) { return first_line(path).rfind("task,repetition,motion_id", 0) == 0; }

std::vector<Motion> load(const FitArgs& a) {
  std::vector<Motion> out;
  for (const std::string& path : a.motions) {
    std::vector<Motion> got;
    if (io::file_extension(path) == ".csv" && is_synergy_csv(path)) {
      got.push_back(io::read_motion_csv(path));
    } else if (io::file_extension(path) == ".csv" && is_hugmp_csv(path)) {
      io::HugmpSelection sel;
      if (!a.subject.empty()) sel.subject = a.subject;
      if (a.task >= 0) sel.task = a.task;
      if (a.repetition >= 0) sel.repetition = a.repetition;
      if (a.motion_id >= 0) sel.motion_id = a.motion_id;
      if (!a.kind.empty()) sel.kind = a.kind;
      if (!a.to.empty()) sel.to = a.to;
      got = io::select_motions(io::read_hugmp_csv(path), sel);
    } else {
      got = io::load_any_motion(path);
    }
    for (Motion& m : got) out.push_back(std::move(m));
  }
  if (a.limit > 0 && static_cast<int>(out.size()) > a.limit) out.resize(static_cast<size_t>(a.limit));
  if (out.empty()) throw UsageError("--motion: no motion matched the selection");
  return out;
}

/// True when the motion stores the angles of exactly this chain's DoFs (a synthesised motion).
bool has_chain_angles(const Chain& chain, const Motion& m) {
  if (m.angles.rows() != chain.num_dofs() || m.angles.cols() < 1) return false;
  for (int k = 0; k < chain.num_dofs(); ++k)
    if (static_cast<size_t>(k) >= m.dof_names.size() || m.dof_names[static_cast<size_t>(k)] != chain.dof_label(k))
      return false;
  return true;
}


/// Stores the fit as one run of `a.archive` (created, or extended when it exists) and returns its id.
std::string archive_fit(const FitArgs& a, const search::FitProblem& problem, const search::FitSummary& s) {
  io::Provenance p = io::current_provenance();
  std::string command = "synergy fit";
  for (const std::string& m : a.motions) command += " --motion " + m;
  command += " --model " + a.model + " --ik " + a.ik.name + " --searcher " + a.searcher + " --seed " +
             std::to_string(a.seed) + " --budget " + std::to_string(a.budget);
  p.study_file = command;
  p.resolved_config = command;
  p.master_seed = a.seed;
  io::ArchiveWriterOptions wo;
  wo.resume = true;  // add to an existing archive
  io::ArchiveWriter writer(a.archive, p, wo);
  std::vector<std::string> ids;
  for (const search::Reference& r : problem.references) {
    std::string id = io::sanitize_id(r.captured.name.empty() ? "motion" : r.captured.name);
    for (int k = 2; std::find(ids.begin(), ids.end(), id) != ids.end(); ++k) id = io::sanitize_id(r.captured.name) + "." + std::to_string(k);
    ids.push_back(id);
    writer.add_motion({id, r.captured});
  }
  const std::string base = "fit." + io::sanitize_id(a.model) + "." + io::sanitize_id(a.ik.name) + "." + io::sanitize_id(a.searcher) + ".s" +
                           std::to_string(a.seed);
  std::string run_id = base;
  for (int k = 2; writer.is_committed(run_id); ++k) run_id = base + "." + std::to_string(k);
  io::CellCoordinates cell;
  cell.model = a.model;
  cell.ik = a.ik.name;
  cell.searcher = a.searcher;
  cell.training_set = ids.size() == 1 ? ids.front() : "fit_" + std::to_string(ids.size()) + "_motions";
  cell.seed = a.seed;
  writer.submit(study::make_run_record(run_id, cell, problem, s, ids));
  writer.finish();
  return run_id;
}

void run(const FitArgs& a) {
  if (a.budget < 1) throw UsageError("--budget: " + std::to_string(a.budget) + ": must be >= 1 evaluation");
  if (a.threads < 0) throw UsageError("--threads: " + std::to_string(a.threads) + ": must be >= 0 (0 = all cores)");
  std::vector<Motion> motions = load(a);

  // The synthesis arm: the one asked for, or the defaults when the motions were synthesised on it,
  // or the default arm with the first captured motion's segment lengths.
  const bool custom_chain = !a.chain.chain_file.empty() || !a.chain.lengths.empty();
  std::shared_ptr<const Chain> chain = std::make_shared<const Chain>(a.chain.build());
  ArmDimensions dims;
  dims.right = !a.chain.left;
  if (!custom_chain && !has_chain_angles(*chain, motions.front())) {
    dims = prep::arm_dimensions_from(prep::measure_segment_lengths(motions.front()), dims);
    chain = std::make_shared<const Chain>(default_arm_chain(dims));
  }

  std::optional<VectorQ> start;
  if (!a.start.empty()) {
    const auto v = parse_list(a.start, "--start-deg");
    if (static_cast<int>(v.size()) != chain->num_dofs())
      throw UsageError("--start-deg: the chain has " + std::to_string(chain->num_dofs()) + " DoFs, got " +
                       std::to_string(v.size()) + " angles");
    VectorQ q(chain->num_dofs());
    for (int k = 0; k < chain->num_dofs(); ++k) q[k] = v[static_cast<size_t>(k)] * std::numbers::pi / 180.0;
    start = q;
  }
  std::optional<Task> fixed_task;
  if (!a.targets.empty()) {
    Task t;
    for (const std::string& s : a.targets) {
      const auto v = parse_list(s, "--target");
      if (v.size() != 3) throw UsageError("--target: expected x,y,z in metres, got '" + s + "'");
      t.targets.push_back({Eigen::Vector3d(v[0], v[1], v[2]), -1});
    }
    fixed_task = t;
  }

  search::FitProblem problem;
  problem.chain = chain;
  problem.model = a.model;
  problem.ik = a.ik.name;
  problem.ik_options = a.ik.options;
  for (Motion& m : motions) {
    search::Reference ref;
    if (start) {
      ref.theta0 = *start;
      ref.captured = std::move(m);
    } else if (has_chain_angles(*chain, m)) {
      ref.theta0 = m.angles.col(0);
      ref.captured = std::move(m);
    } else {
      const prep::RetargetResult r = prep::fit_initial_posture(*chain, m, dims);
      ref.theta0 = r.theta0;
      ref.captured = prep::to_chain_frame(m, r.root);
    }
    ref.task = fixed_task ? *fixed_task : prep::extract_task(ref.captured);
    if (ref.task.targets.empty())
      throw UsageError("motion '" + ref.captured.name + "': no reach found; give --target x,y,z");
    problem.references.push_back(std::move(ref));
  }
  if (const std::string e = problem.validate(); !e.empty()) throw UsageError(e);

  search::Engine engine(a.threads);
  search::SearchSettings settings;
  settings.budget = a.budget;
  settings.seed = a.seed;
  settings.population = a.population;
  if (const std::string e = settings.validate(); !e.empty()) throw UsageError(e);
  const search::FitSummary s = search::fit(engine, problem, a.searcher, settings);
  std::string run_id;
  if (!a.archive.empty()) run_id = archive_fit(a, problem, s);
  const auto model = make_synergy_model(a.model);
  const std::vector<std::string> names = model->parameter_names(chain->num_dofs());
  const std::vector<double> params(s.best_params.data(), s.best_params.data() + s.best_params.size());

  if (a.json) {
    std::string name_list = "[";
    for (size_t i = 0; i < names.size(); ++i) name_list += (i ? "," : "") + json_string(names[i]);
    name_list += "]";
    std::cout << JsonObject()
                     .str("searcher", s.searcher)
                     .str("model", model->name())
                     .str("ik", a.ik.name)
                     .str("chain", chain->name())
                     .integer("motions", static_cast<long long>(problem.references.size()))
                     .num("distance", s.best_distance)
                     .num("score", s.best_score)
                     .array("parameters", params)
                     .raw("parameter_names", name_list)
                     .integer("evaluations", s.evaluations)
                     .integer("budget", a.budget)
                     .integer("generations", s.generations)
                     .num("seconds", s.seconds)
                     .integer("seed", static_cast<long long>(s.seed))
                     .integer("pagmo_seed", s.pagmo_seed)
                     .integer("threads", engine.threads())
                     .str("stop", search::fit_stop_name(s.stop))
                     .str("message", s.message)
                     .num("initial_best", s.history.empty() ? s.best_score : s.history.front().best)
                     .str("archive", a.archive)
                     .str("run_id", run_id)
                     .dump()
              << "\n";
    return;
  }
  std::printf("fit %s with %s (IK %s) on %zu motion(s), chain %s, seed %llu, %d thread(s)\n", model->name().c_str(),
              s.searcher.c_str(), a.ik.name.c_str(), problem.references.size(), chain->name().c_str(),
              static_cast<unsigned long long>(s.seed), engine.threads());
  std::printf("distance %.4f cm (mean over %zu motion(s)), %lld of %lld evaluations, %d generations, %.2f s, stop: %s\n",
              s.best_distance * 100.0, problem.references.size(), static_cast<long long>(s.evaluations),
              static_cast<long long>(a.budget), s.generations, s.seconds, std::string(search::fit_stop_name(s.stop)).c_str());
  if (s.pagmo_seed >= 0) std::printf("pagmo seed %lld (%s)\n", static_cast<long long>(s.pagmo_seed), s.message.c_str());
  if (!run_id.empty()) std::printf("archived as run %s in %s\n", run_id.c_str(), a.archive.c_str());
  std::printf("parameters:");
  for (size_t i = 0; i < params.size(); ++i) std::printf(" %s=%.6g", names[i].c_str(), params[i]);
  std::printf("\n");
}

}  // namespace

void add_fit_command(CLI::App& app) {
  auto a = std::make_shared<FitArgs>();
  CLI::App* cmd = app.add_subcommand("fit", "Learn a synergy model's parameters from motions (the paper's fitting)");
  a->chain.add(*cmd);
  a->ik.add(*cmd);
  cmd->add_option("--motion", a->motions,
                  "Motion file: synergy CSV (synthesize --out), HuG-MP S0i_trajs.csv, BVH or AMC; repeatable")
      ->required();
  cmd->add_option("--subject", a->subject, "HuG-MP selection: subject (S01…)");
  cmd->add_option("--task", a->task, "HuG-MP selection: task number");
  cmd->add_option("--repetition", a->repetition, "HuG-MP selection: repetition");
  cmd->add_option("--motion-id", a->motion_id, "HuG-MP selection: motion id");
  cmd->add_option("--kind", a->kind, "HuG-MP selection: kind (reach, return, …)");
  cmd->add_option("--to", a->to, "HuG-MP selection: end posture code (1–12, R, …)");
  cmd->add_option("--limit", a->limit, "Use at most this many motions (0 = all)")->check(CLI::NonNegativeNumber);
  cmd->add_option("--target", a->targets,
                  "Task target x,y,z in metres (chain frame) for every motion; repeat for a sequence "
                  "(default: the task extracted from each motion)");
  cmd->add_option("--start-deg", a->start, "Initial posture Θ0 in degrees for every motion (default: from the motion)");
  cmd->add_option("--model", a->model, "Synergy model: SA, SB, SC, SD or GAIN-TIME")->capture_default_str();
  cmd->add_option("--searcher", a->searcher, "Searcher: anneal (the paper's), cmaes, de, xnes, pagmo_sa or registered")
      ->capture_default_str();
  cmd->add_option("--seed", a->seed, "Seed of the random streams")->capture_default_str();
  cmd->add_option("--threads", a->threads, "Worker threads (0 = all cores)")->capture_default_str();
  cmd->add_option("--budget", a->budget, "Budget in evaluations (one motion synthesised and scored)")
      ->capture_default_str();
  cmd->add_option("--population", a->population, "Population size (0 = the searcher's default)")
      ->check(CLI::NonNegativeNumber);
  cmd->add_flag("--json", a->json, "Print a JSON summary");
  cmd->add_option("--archive", a->archive,
                  "Also store the run in this HDF5 archive (created or extended; see docs/archive.md)");
  cmd->callback([a] { run(*a); });
}

}  // namespace synergy::cli
