// synergy fit: learn a synergy model's parameters from motions. A one-cell study (study/fit.hpp,
// the same one the Python package's synergy.fit runs) through the runner of `synergy sweep`, so a
// fit retargets, names, seeds, budgets and archives exactly as a study does: the arm from the
// motions' median segment lengths (or --chain, --arm-lengths), Θ0 fitted to each motion's first
// frame (or its stored angles, or --start-deg), the budget per training motion, run id
// GROUP.MODEL.IK.SEARCHER.sSEED with GROUP naming the motions (study::fit_group_id, docs/cli.md).
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <iostream>
#include <memory>
#include <numbers>
#include <optional>

#include "apps/capture_args.hpp"
#include "apps/cli_common.hpp"
#include "apps/json_output.hpp"
#include <synergy/core/errors.hpp>
#include <synergy/core/synergy_model.hpp>
#include <synergy/archive/archive.hpp>
#include <synergy/io/load_motion.hpp>
#include <synergy/search/searcher.hpp>
#include <synergy/study/bounds.hpp>
#include <synergy/study/fit.hpp>

#include <unistd.h>

namespace synergy::cli {
namespace {

namespace fs = std::filesystem;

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
  std::string searcher = search::kDefaultSearcher;
  std::uint64_t seed = 1;
  int threads = 0;
  std::int64_t budget = 20000;
  int population = 0;
  std::string evaluation = "batched";
  bool json = false;
  std::string archive;
  std::string command;  // the command line, for provenance
};

/// "a, b, c" for up to `shown` names, else the first `shown` and "… (N in all)".
std::string abbreviated_list(const std::vector<std::string>& names, std::size_t shown) {
  std::string out;
  for (std::size_t i = 0; i < names.size() && i < shown; ++i) out += (i ? ", " : "") + names[i];
  if (names.size() > shown) out += ", … (" + std::to_string(names.size()) + " in all)";
  return out;
}

/// The fit request of the command line (the library checks the rest, naming the field).
study::FitRequest fit_request(const FitArgs& a) {
  if (a.budget < 1) throw UsageError("--budget: " + std::to_string(a.budget) + ": must be >= 1 evaluation");
  if (a.threads < 0) throw UsageError("--threads: " + std::to_string(a.threads) + ": must be >= 0 (0 = all cores)");
  try {
    (void)make_synergy_model(a.model);
    (void)make_ik_optimiser(a.ik.name, a.ik.options);
    (void)search::searcher_registration(a.searcher);
  } catch (const InputError& e) {
    throw UsageError(e.what());
  }
  study::FitRequest r;
  r.command = a.command;
  r.archive = a.archive;
  r.motions = a.motions;
  r.left_arm = a.chain.left;
  if (!a.subject.empty()) r.select.subjects = {a.subject};
  if (a.task >= 0) r.select.tasks = {a.task};
  if (a.repetition >= 0) r.select.repetitions = {a.repetition};
  if (a.motion_id >= 0) r.select.motion_ids = {a.motion_id};
  if (!a.kind.empty()) r.select.kinds = {a.kind};
  if (!a.to.empty()) r.select.targets = {a.to};
  r.select.limit = a.limit;
  r.model = a.model;
  r.ik = a.ik.name;
  r.ik_options = a.ik.options;
  r.searcher = a.searcher;
  r.seed = a.seed;
  r.budget = a.budget;
  r.population = a.population;
  r.evaluation = search::parse_evaluation(a.evaluation).value();  // checked by CLI::IsMember
  if (!a.chain.chain_file.empty() || !a.chain.lengths.empty())
    r.chain = std::make_shared<const Chain>(a.chain.build());
  for (const std::string& t : a.targets) {
    const auto v = parse_list(t, "--target");
    if (v.size() != 3) throw UsageError("--target: expected x,y,z in metres, got '" + t + "'");
    r.targets.emplace_back(v[0], v[1], v[2]);
  }
  if (!a.start.empty()) {
    const auto v = parse_list(a.start, "--start-deg");
    VectorQ q(static_cast<Eigen::Index>(v.size()));
    for (size_t k = 0; k < v.size(); ++k) q[static_cast<Eigen::Index>(k)] = v[k] * std::numbers::pi / 180.0;
    r.theta0 = q;
  }
  return r;
}

void run(const FitArgs& a) {
  if (!a.archive.empty()) {
    io::OutputGuard guard("fit", false);
    for (const std::string& m : a.motions) {
      std::error_code ec;
      if (fs::is_directory(m, ec)) guard.input_tree(m, "a motion folder this command reads");
      else guard.input(m, "a motion file this command reads");
    }
    guard.input(a.chain.chain_file, "the chain file this command reads");
    write_archive(guard, "--archive", a.archive);
  }
  study::SweepOptions opt;
  opt.threads = a.threads;
  // sweep's progress line, on a terminal only: a fit's output is its summary.
  const bool tty = ::isatty(STDERR_FILENO) != 0;
  if (tty) {
    opt.progress_interval = 0.5;
    opt.progress = progress_printer(true, "fit");
  }
  study::FitOutcome outcome;
  try {
    outcome = study::run_fit(fit_request(a), opt);
    if (tty) std::fprintf(stderr, "\n");
  } catch (const InputError& e) {
    if (tty) std::fprintf(stderr, "\n");
    // The one library check that names a flag the CLI spells differently.
    const std::string m = e.what();
    if (m.rfind("theta0: ", 0) == 0) throw UsageError("--start-deg: " + m.substr(8));
    throw;
  }
  const archive::RunRecord& r = outcome.record;
  const study::TrainingGroup& group = outcome.group;
  const std::string& archive = outcome.archive;
  const std::size_t n = group.motions.size();
  const int generations = r.history.empty() ? 0 : static_cast<int>(r.history.size()) - 1;
  const auto pagmo = r.cell.extra.find("pagmo_seed");
  const long long pagmo_seed = pagmo == r.cell.extra.end() ? -1 : std::stoll(pagmo->second);
  const std::vector<double> params(r.best_parameters.data(), r.best_parameters.data() + r.best_parameters.size());
  const int threads = search::Engine(a.threads).threads();
  std::vector<std::string> names;
  for (const study::TrainingMotion& m : group.motions) names.push_back(m.id);
  std::vector<std::string> warnings;
  {
    const auto model = make_synergy_model(r.model);
    Eigen::VectorXd lower, upper;
    model->bounds(group.chain->num_dofs(), lower, upper);
    warnings = study::bound_warnings(r.parameter_names, r.best_parameters, lower, upper);
  }

  if (a.json) {
    Json j;
    j["searcher"] = r.cell.searcher;
    j["model"] = r.model;
    j["ik"] = r.ik;
    j["chain"] = group.chain->name();
    j["motions"] = n;
    j["motion_ids"] = names;
    j["warnings"] = warnings;
    j["distance_m"] = r.best_distance;
    j["score_m"] = r.best_distance * static_cast<double>(n);
    j["parameters"] = params;
    j["parameter_names"] = r.parameter_names;
    j["evaluations"] = r.evaluations;
    j["budget"] = a.budget * static_cast<std::int64_t>(n);
    j["generations"] = generations;
    j["seconds"] = r.wall_time_s;
    j["seed"] = a.seed;
    j["pagmo_seed"] = pagmo_seed;
    j["threads"] = threads;
    j["evaluation"] = r.evaluation;
    if (r.evaluation == "batched") {
      j["simd_isa"] = r.simd_isa;
      j["batch_lanes"] = r.batch_lanes;
      j["search_distance_m"] = r.search_distance;
    }
    j["stop"] = r.stop_reason;
    j["message"] = r.message;
    j["initial_best_m"] = r.history.empty() ? r.best_distance : r.history.front().best / static_cast<double>(n);
    j["archive"] = archive;
    j["run_id"] = archive.empty() ? std::string() : r.run_id;
    print_json(std::cout, j);
    return;
  }
  std::printf("fit %s with %s (IK %s) on %zu motion(s), chain %s, seed %llu, %d thread(s)\n", r.model.c_str(),
              r.cell.searcher.c_str(), r.ik.c_str(), n, group.chain->name().c_str(),
              static_cast<unsigned long long>(a.seed), threads);
  std::printf("distance %.4f cm (mean over %zu motion(s)), %lld of %lld evaluations, %d generations, %.2f s, stop: %s\n",
              r.best_distance * 100.0, n, static_cast<long long>(r.evaluations),
              static_cast<long long>(a.budget * static_cast<std::int64_t>(n)), generations, r.wall_time_s,
              r.stop_reason.c_str());
  std::printf("motions: %s\n", abbreviated_list(names, 10).c_str());
  if (r.evaluation == "batched")
    std::printf("evaluated in batches of %d (%s); the search's own best %.4f cm\n", r.batch_lanes, r.simd_isa.c_str(),
                r.search_distance * 100.0);
  if (pagmo_seed >= 0) std::printf("pagmo seed %lld (%s)\n", pagmo_seed, r.message.c_str());
  if (!archive.empty()) std::printf("archived as run %s in %s\n", r.run_id.c_str(), archive.c_str());
  std::printf("parameters:");
  for (size_t i = 0; i < params.size(); ++i) std::printf(" %s=%.6g", r.parameter_names[i].c_str(), params[i]);
  std::printf("\n");
  for (const std::string& w : warnings) std::printf("warning: %s\n", w.c_str());
}

}  // namespace

void add_fit_command(CLI::App& app) {
  auto a = std::make_shared<FitArgs>();
  CLI::App* cmd = app.add_subcommand(
      "fit", "Learn a synergy model's parameters from motions (a one-cell study: same retargeting, seeds and archive)");
  a->chain.add(*cmd);
  a->ik.add(*cmd);
  cmd->add_option("--motion", a->motions,
                  "Motion file: " + capture_formats_help() + ", e.g. synergy CSV (synthesize --out); "
                  "repeatable (all are fitted together)")
      ->required();
  cmd->add_option("--subject", a->subject, "HuG-MP selection: subject (S01…)");
  cmd->add_option("--task", a->task, "HuG-MP selection: task number");
  cmd->add_option("--repetition", a->repetition, "HuG-MP selection: repetition");
  cmd->add_option("--motion-id", a->motion_id, "HuG-MP selection: motion id");
  cmd->add_option("--kind", a->kind, "HuG-MP selection: kind (reach, return, …)");
  cmd->add_option("--to", a->to, "HuG-MP selection: end posture code (1–12, R, …)");
  const std::vector<OptionSpec> fit = option_specs<study::StudyConfig>();
  cmd->add_option("--limit", a->limit, "Use at most this many motions of each file (0 = all)")
      ->check(described_argument("limit"));
  cmd->add_option("--target", a->targets,
                  "Task target x,y,z in metres (chain frame) for every motion; repeat for a sequence "
                  "(default: the task of each motion)");
  cmd->add_option("--start-deg", a->start, "Initial posture Θ0 in degrees for every motion (default: fitted)");
  cmd->add_option("--model", a->model, "Synergy model: SA, SB, SC, SD or GAIN-TIME")->capture_default_str();
  cmd->add_option("--searcher", a->searcher, "Searcher: anneal_adaptive (the default: the paper's rule with adaptive steps), anneal (the paper's "
                  "Algorithm 1), cmaes, de, xnes, pagmo_sa, pso_gen, gaco or registered")
      ->capture_default_str();
  cmd->add_option("--seed", a->seed, "Seed (the value of the study's seeds axis; run id …sSEED)")
      ->capture_default_str()
      ->check(described_argument("seed"));
  cmd->add_option("--threads", a->threads, "Worker threads (0 = all cores)")
      ->capture_default_str()
      ->check(described_argument("threads"));
  cmd->add_option("--budget", a->budget,
                  "Evaluations per motion (one evaluation = one motion synthesised and scored): a fit on n motions "
                  "gets n times this")
      ->capture_default_str()
      ->check(described_value(*find_option_spec(fit, "budget")));
  cmd->add_option("--population", a->population, "Population size (0 = the searcher's default)")
      ->check(described_value(*find_option_spec(fit, "population")));
  cmd->add_option("--evaluation", a->evaluation,
                  "batched: several parameter vectors per SIMD batch where the model and optimiser allow; scalar: "
                  "one at a time (same values up to rounding)")
      ->check(CLI::IsMember({"batched", "scalar"}))
      ->capture_default_str();
  cmd->add_flag("--json", a->json, "Print a JSON summary (SI units)");
  cmd->add_option("--archive", a->archive,
                  "Also store the run in this HDF5 archive (created or extended; run ids name the motions: docs/cli.md)");
  cmd->callback([a] {
    a->command = "synergy fit";
    for (const std::string& m : a->motions) a->command += " --motion " + m;
    a->command += " --model " + a->model + " --ik " + a->ik.name + " --searcher " + a->searcher + " --seed " +
                  std::to_string(a->seed) + " --budget " + std::to_string(a->budget);
    run(*a);
  });
}

}  // namespace synergy::cli
