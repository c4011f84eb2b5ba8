// synergy sweep: run a study file's sweep on the engine and store every run in the HDF5 archive.
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <iostream>
#include <optional>
#include <vector>
#include <filesystem>
#include <set>
#include <algorithm>
#include <functional>
#include <memory>

#include <unistd.h>

#include <csignal>
#include <signal.h>

#include "apps/cli_common.hpp"
#include <synergy/cluster/mpi_sweep.hpp>
#include <synergy/core/errors.hpp>
#include <synergy/archive/archive.hpp>
#include <synergy/study/generalise.hpp>
#include <synergy/study/sweep.hpp>

namespace synergy::cli {
namespace {

struct SweepArgs {
  std::string study;
  std::string out;
  std::string data_root;
  int threads = 0;
  std::int64_t budget = 0;
  std::string evaluation;
  int limit = 0;
  std::string seeds_text;
  std::vector<std::uint64_t> seeds;
  bool resume = false;
  bool no_archive = false;
  bool quiet = false;
  bool dry_run = false;
  bool mpi = false;
  std::string runs_dir;
};

/// --seeds "1,2,3": a non-empty list of integers, each checked against the seed's description.
std::vector<std::uint64_t> parse_seeds(const std::string& text) {
  const OptionSpec& spec = argument_spec("seed");
  std::vector<std::uint64_t> out;
  std::size_t pos = 0;
  while (pos <= text.size()) {
    const std::size_t comma = std::min(text.find(',', pos), text.size());
    std::string item = text.substr(pos, comma - pos);
    while (!item.empty() && item.front() == ' ') item.erase(item.begin());
    while (!item.empty() && item.back() == ' ') item.pop_back();
    if (const std::string e = check_argument_text(spec, item, "--seeds"); !e.empty())
      throw UsageError(e + " (expected a list of integers, e.g. 1,2,3)");
    out.push_back(std::stoull(item));
    pos = comma + 1;
  }
  return out;
}

/// SIGTERM (a batch system's time limit) and SIGINT set this: every worker ends its current
/// evaluation, what is committed stays, and --resume finishes the study.
search::StopFlag stop_signal{false};
void on_stop_signal(int sig) {
  if (stop_signal.exchange(true)) {  // a second signal: stop now, the default way
    std::signal(sig, SIG_DFL);
    std::raise(sig);
  }
}

void install_stop_handlers() {
  struct sigaction sa {};
  sa.sa_handler = on_stop_signal;
  sigemptyset(&sa.sa_mask);
  sigaction(SIGTERM, &sa, nullptr);
  sigaction(SIGINT, &sa, nullptr);
}

/// sweep --dry-run: every run the study would make, its phase and estimated work, and whether the
/// archive already holds it; nothing is run or written.
void print_plan(const study::StudyConfig& study, const study::StudyPlan& plan) {
  std::set<std::string> committed;
  std::error_code ec;
  if (std::filesystem::exists(study.output, ec) || std::filesystem::exists(archive::runs_folder(study.output), ec))
    for (const std::string& id : archive::ArchiveReader(study.output).run_ids()) committed.insert(id);
  std::size_t width = 6;
  for (const study::SweepJob& j : plan.jobs) width = std::max(width, j.run_id.size());
  double todo = 0, budgeted = 0;
  std::size_t done = 0;
  // work: the cost model's frame-evaluations (docs/cluster.md), what the ETA and the distributed
  // runner's largest-first order go by.
  std::printf("%-*s  %5s  %12s  %14s  %s\n", static_cast<int>(width), "run_id", "phase", "evaluations", "work",
              "archive");
  for (const study::SweepJob& j : plan.jobs) {
    const bool have = committed.count(j.run_id) > 0;
    budgeted += j.evaluations;
    if (have) ++done;
    else todo += j.evaluations;
    std::printf("%-*s  %5d  %12.0f  %14.0f  %s\n", static_cast<int>(width), j.run_id.c_str(), j.phase, j.evaluations,
                j.cost, have ? "committed" : "-");
  }
  std::printf("# %zu runs, %.0f evaluations budgeted; %zu already in %s, %.0f evaluations to do\n", plan.jobs.size(),
              budgeted, done, study.output.c_str(), todo);
}

/// A stop (SIGTERM, SIGINT) as the one line the sweep ends with, exit 1.
Failure stopped_by_signal(const search::Stopped& e) {
  std::string what = e.what();
  if (what.rfind("stopped: ", 0) == 0) what = what.substr(9);
  return Failure("sweep stopped by a signal: " + what);
}

#ifdef SYNERGY_HAVE_MPI
void run_mpi(const SweepArgs& a, const study::StudyConfig& study) {
  int code = 0;
  {
    cluster::MpiSession session;
    cluster::MpiSweepOptions o;
    o.sweep.threads = a.threads;
    o.sweep.resume = a.resume;
    o.sweep.stop = &stop_signal;
    const bool tty = ::isatty(STDERR_FILENO);
    if (session.rank() == 0 && !a.quiet) {
      std::cerr << "sweep: data root " << study.data_root << " (" << study.data_root_origin << ")\n";
      o.sweep.progress = progress_printer(tty, "sweep");
      o.sweep.progress_interval = tty ? 1.0 : 10.0;
    }
    o.runs_dir = a.runs_dir;
    // "%r" in --runs-dir is the rank (several ranks on one node, each its own folder).
    for (std::size_t at; (at = o.runs_dir.find("%r")) != std::string::npos;)
      o.runs_dir.replace(at, 2, std::to_string(session.rank()));
    if (session.rank() == 0 && !a.quiet)
      std::cerr << "sweep: study '" << study.name << "' from " << a.study << " on " << session.size() << " MPI ranks"
                << (a.threads ? " × " + std::to_string(a.threads) + " threads" : "") << "\n";
    // Errors are printed here, before MPI_Finalize: the launcher stops forwarding output after it.
    const auto fail = [&](int c, const std::string& line) {
      if (session.rank() == 0) std::cerr << (tty && !a.quiet ? "\n" : "") << "synergy: " << line << "\n" << std::flush;
      code = c;
    };
    try {
      const cluster::MpiSweepResult m = cluster::run_study_mpi(session, study, o);
      if (session.rank() == 0) {
        const study::SweepResult& r = m.sweep;
        if (tty && !a.quiet) std::fprintf(stderr, "\n");
        std::cerr << "sweep: " << r.progress.done << " runs in " << study::duration_text(r.progress.seconds) << " ("
                  << r.progress.failed << " failed, " << r.progress.skipped
                  << " already done); ranks' busy time: slowest/mean = " << std::to_string(r.balance).substr(0, 5)
                  << "; " << static_cast<long long>(std::llround(r.jobs_per_second))
                  << " jobs handed out per second; coordinator "
                  << static_cast<long long>(std::llround(m.coordinator_seconds_per_job * 1e6)) << " µs per job (at most "
                  << (m.coordinator_seconds_per_job > 0
                          ? std::to_string(static_cast<long long>(std::llround(1.0 / m.coordinator_seconds_per_job)))
                          : std::string("-"))
                  << " per second)\n";
        std::cout << "archive: " << r.merge.path << " (" << r.merge.runs << " runs, " << r.merge.motions
                  << " motions); see: synergy report " << r.merge.path << "\n"
                  << std::flush;
      }
    } catch (const cluster::QuietExit& e) {
      code = e.code;
    } catch (const search::Stopped& e) {
      fail(1, stopped_by_signal(e).what());
    } catch (const std::exception& e) {
      fail(exit_code(error_kind(e)), error_line(e));
    }
  }
  if (code != 0) throw ExitCode(code);
}
#endif

void run(const SweepArgs& a) {
  int launched = 0;
  if (cluster::launched_with_several_ranks(&launched) && !a.mpi)
    throw UsageError("sweep: started as one of " + std::to_string(launched) +
                     " MPI ranks without --mpi: every rank would run the whole study; add --mpi (docs/cluster.md)");
#ifndef SYNERGY_HAVE_MPI
  if (a.mpi)
    throw UsageError("--mpi: this synergy was built without MPI; install libopenmpi-dev and openmpi-bin (Debian) and "
                     "rebuild (cmake -DSYNERGY_MPI=ON), see docs/cluster.md");
#endif
  if (!a.runs_dir.empty() && !a.mpi) throw UsageError("--runs-dir: only with --mpi (each rank's local folder)");
  install_stop_handlers();
  const io::DataRoot root = io::data_root_override(a.data_root);
  if (!root.warning.empty() && !a.quiet) std::cerr << "sweep: warning: " << root.warning << "\n";
  study::StudyConfig study = study::read_study(a.study, root);
  if (!a.out.empty()) study.output = a.out;
  if (a.budget > 0) study.budget = a.budget;
  if (!a.evaluation.empty())
    study.evaluation = search::parse_evaluation(a.evaluation).value();  // checked by CLI::IsMember
  if (!a.seeds.empty()) study.seeds = a.seeds;
  if (a.limit > 0)
    for (study::MotionSource& s : study.sources) s.select.limit = a.limit;
  // Overrides are recorded with the configuration (study::StudyConfig::overrides).
  std::string overrides;
  if (a.budget > 0) overrides += " --budget " + std::to_string(a.budget);
  if (!a.evaluation.empty()) overrides += " --evaluation " + a.evaluation;
  if (a.limit > 0) overrides += " --limit " + std::to_string(a.limit);
  if (!a.seeds.empty()) {
    overrides += " --seeds ";
    for (size_t i = 0; i < a.seeds.size(); ++i) overrides += (i ? "," : "") + std::to_string(a.seeds[i]);
  }
  if (!a.data_root.empty()) overrides += " --data-root " + a.data_root;
  if (a.threads > 0) overrides += " --threads " + std::to_string(a.threads);
  if (!overrides.empty()) study.overrides.push_back("command-line overrides:" + overrides);
  if (!a.no_archive && !a.dry_run) {
    // The archive is never the study file or one of its sources (the writer refuses an existing
    // archive unless resuming).
    io::OutputGuard guard("sweep", false);
    guard.input(a.study, "the study file this command reads");
    for (const study::MotionSource& s : study.sources) {
      if (s.motions) continue;
      std::error_code ec;
      if (std::filesystem::is_directory(s.path, ec)) guard.input_tree(s.path, "a source folder the study reads");
      else guard.input(s.path, "a source file the study reads");
      guard.input(s.skeleton, "a skeleton the study reads");
    }
    write_archive(guard, a.out.empty() ? "[study] output" : "--out", study.output);
  }
  if (a.mpi) {
    if (a.no_archive || a.dry_run) throw UsageError("--mpi: not with --no-archive or --dry-run");
#ifdef SYNERGY_HAVE_MPI
    run_mpi(a, study);
#endif
    return;
  }
  std::cerr << "sweep: study '" << study.name << "' from " << a.study << "\n";
  if (!a.quiet) std::cerr << "sweep: data root " << study.data_root << " (" << study.data_root_origin << ")\n";
  const auto groups = study::resolve_training_groups(study);
  size_t motions = 0;
  std::set<std::string> warnings;  // once each, in order
  for (const auto& g : groups) {
    motions += g.motions.size();
    for (const auto& m : g.motions)
      if (const auto w = m.captured.tags.find("warnings"); w != m.captured.tags.end()) warnings.insert(w->second);
  }
  for (const std::string& w : warnings) std::cerr << w << "\n";
  const study::StudyPlan plan = study::plan_study(study, groups);  // once: folds retarget their motions
  if (!plan.generalisation) {
    std::cerr << "sweep: " << motions << " motions in " << groups.size() << " training groups ("
              << study::grouping_name(study.grouping) << "), " << plan.cells.size() << " runs, budget " << study.budget
              << " evaluations each\n";
  } else {
    const study::GeneralisationPlan& g = *plan.generalisation;
    std::cerr << "sweep: generalisation over " << motions << " motions: " << g.motion_fits.size()
              << " per-motion fits (budget " << study.budget << "), " << g.folds.size() << " folds with "
              << g.fold_fits.size() << " fold fits, then " << g.transfers.size() << " transfers\n";
  }
  if (a.dry_run) {
    print_plan(study, plan);
    return;
  }
  study::SweepOptions opt;
  opt.threads = a.threads;
  opt.resume = a.resume;
  opt.write_archive = !a.no_archive;
  const bool tty = ::isatty(STDERR_FILENO);
  if (!a.quiet) {
    opt.progress_interval = tty ? 0.5 : 1.0;
    opt.progress = progress_printer(tty, "sweep");
  }
  opt.stop = &stop_signal;
  study::SweepResult r;
  try {
    r = study::run_study(study, plan, opt);
  } catch (const search::Stopped& e) {
    if (tty && !a.quiet) std::fprintf(stderr, "\n");
    throw stopped_by_signal(e);
  }
  if (tty && !a.quiet) std::fprintf(stderr, "\n");
  std::cerr << "sweep: " << r.progress.done << " runs in " << study::duration_text(r.progress.seconds) << " ("
            << r.progress.failed << " failed, " << r.progress.skipped << " already done)\n";
  if (!a.no_archive && !a.quiet)
    std::fprintf(stderr, "sweep: archive: %.3g s of commits on the writer thread, %.3g s to consolidate\n",
                 r.archive_seconds, r.merge_seconds);
  if (!a.no_archive)
    std::cout << "archive: " << r.merge.path << " (" << r.merge.runs << " runs, " << r.merge.motions
              << " motions); see: synergy report " << r.merge.path << "\n";
}

}  // namespace

void add_sweep_command(CLI::App& app) {
  auto args = std::make_shared<SweepArgs>();
  CLI::App* cmd = app.add_subcommand("sweep", "Run a study's sweep (models x optimisers x searchers x motions x seeds)");
  cmd->add_option("study", args->study, "Study file (TOML, see docs/study.md)")->required()->check(CLI::ExistingFile);
  cmd->add_option("--out", args->out, "Archive to write (default: the study's [study] output)");
  cmd->add_option("--data-root", args->data_root, "Folder that source paths are relative to; first given wins: --data-root, SYNERGY_DATA, SYNERGY_MOCAP_DIR, "
                  "the study's [data] root, the study's folder (docs/study.md)");
  const std::vector<OptionSpec> fit = option_specs<study::StudyConfig>();
  cmd->add_option("--threads", args->threads, "Worker threads (0 = all cores)")->check(described_argument("threads"));
  cmd->add_option("--budget", args->budget, "Evaluations per fit (overrides [fit] budget)")
      ->check(described_value(*find_option_spec(fit, "budget")));
  cmd->add_option("--evaluation", args->evaluation,
                  "batched or scalar (overrides [fit] evaluation; batched: several parameter vectors per SIMD batch)")
      ->check(CLI::IsMember({"batched", "scalar"}));
  cmd->add_option("--limit", args->limit,
                  "Keep the first N motions of every source (overrides each source's limit; 0: keep them; for quick "
                  "looks)")
      ->check(described_argument("limit"));
  // Each value is checked as text, before conversion: "-1" is refused, not wrapped to 2^64 − 1.
  cmd->add_option("--seeds", args->seeds_text, "Values of the seeds axis, e.g. 1,2,3 (overrides [sweep] seeds)")
      ->each([args](const std::string& text) { args->seeds = parse_seeds(text); });
  cmd->add_flag("--resume", args->resume, "Continue an interrupted sweep: redo only runs not yet committed");
  cmd->add_flag("--no-archive", args->no_archive, "Run without writing an archive (timing)");
  cmd->add_flag("--quiet", args->quiet, "No progress output");
  cmd->add_flag("--mpi", args->mpi,
                "Run over the MPI ranks this process is one of (mpirun -np N synergy sweep STUDY --mpi; docs/cluster.md)");
  cmd->add_option("--runs-dir", args->runs_dir,
                  "With --mpi, no shared filesystem: each rank commits its runs in this local folder (%r: the rank) "
                  "and streams them to rank 0");
  cmd->add_flag("--dry-run", args->dry_run,
                "List the runs (run ids, phase, estimated work, already committed or not) without running anything");
  cmd->callback([args] { run(*args); });
}

}  // namespace synergy::cli
