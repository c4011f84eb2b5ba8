// synergy report: the paper's tables from an archive, as text, CSV or JSON; figures with --plots.
#include <spawn.h>
#include <sys/wait.h>
#include <unistd.h>

#include <fcntl.h>
#include <signal.h>

#include <algorithm>
#include <cerrno>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <iostream>
#include <optional>
#include <sstream>
#include <string>
#include <vector>

#include "apps/cli_common.hpp"
#include <synergy/core/errors.hpp>
#include <synergy/io/text_file.hpp>
#include <synergy/core/validation.hpp>
#include <synergy/study/recovery.hpp>
#include <synergy/study/report.hpp>

extern char** environ;

namespace synergy::cli {
namespace {

struct ReportArgs {
  std::string archive;
  bool csv = false, json = false;
  std::string versus = "SC";
  double alpha = study::kSignificance;
  std::string ik = "JT";
  std::string plots;
  std::string speed_csv;
  bool speed_fidelity = false;
  bool force = false;
};

/// The figure script plot_results.py (find_shipped_file: $SYNERGY_SCRIPTS_DIR, the installed
/// share/synergy/scripts/, the source tree's scripts/). Throws UsageError listing every place looked.
std::string plot_script() {
  const ShippedFile f = find_shipped_file("SYNERGY_SCRIPTS_DIR", "plot_results.py", SYNERGY_SCRIPTS_FROM_BINDIR,
                                          SYNERGY_SOURCE_SCRIPTS_DIR);
  if (!f.path.empty()) return f.path;
  throw UsageError("--plots: figure script not found: " + f.looked +
                   (f.from_env ? " ($SYNERGY_SCRIPTS_DIR)" : " (set SYNERGY_SCRIPTS_DIR to its folder)"));
}

std::string speed_table(const study::SpeedProfiles& profiles) {
  std::ostringstream text;
  study::write_speed_table_csv(text, profiles);
  return text.str();
}

/// Runs the figure script with `folder` as its output folder; its messages go to standard error
/// (standard output is the report, maybe --csv), with `folder` named `shown` in them.
void run_plot_script(const std::string& script, const ReportArgs& a, const std::string& folder,
                     const std::string& shown) {
  // No shell: the script and its arguments go to posix_spawn as a vector, so no archive or
  // folder name is ever interpreted.
  const std::vector<std::string> args{"/usr/bin/python3", script, a.archive, folder,
                                      "--versus", a.versus, "--ik", a.ik};
  std::vector<char*> argv;
  for (const std::string& arg : args) argv.push_back(const_cast<char*>(arg.c_str()));
  argv.push_back(nullptr);
  std::cout.flush();
  int out[2];
  if (::pipe2(out, O_CLOEXEC) != 0) throw Failure("--plots: cannot make a pipe: " + std::string(std::strerror(errno)));
  posix_spawn_file_actions_t actions;
  posix_spawn_file_actions_init(&actions);
  posix_spawn_file_actions_adddup2(&actions, out[1], STDOUT_FILENO);
  // The script gets the signals this process waits for (remove_temporaries_on_signal) back.
  posix_spawnattr_t attr;
  posix_spawnattr_init(&attr);
  sigset_t none, defaults;
  sigemptyset(&none);
  sigemptyset(&defaults);
  for (const int s : {SIGINT, SIGTERM, SIGHUP, SIGPIPE}) sigaddset(&defaults, s);
  posix_spawnattr_setsigmask(&attr, &none);
  posix_spawnattr_setsigdefault(&attr, &defaults);
  posix_spawnattr_setflags(&attr, POSIX_SPAWN_SETSIGMASK | POSIX_SPAWN_SETSIGDEF);
  pid_t pid = 0;
  const int rc = ::posix_spawn(&pid, argv[0], &actions, &attr, argv.data(), environ);
  posix_spawn_file_actions_destroy(&actions);
  posix_spawnattr_destroy(&attr);
  ::close(out[1]);
  const SignalChild child(rc == 0 ? pid : 0);
  if (rc != 0) {
    ::close(out[0]);
    throw Failure("--plots: cannot run /usr/bin/python3: " + std::string(std::strerror(rc)));
  }
  std::string text;
  char buf[4096];
  for (ssize_t n; (n = ::read(out[0], buf, sizeof buf)) != 0;) {
    if (n < 0 && errno == EINTR) continue;
    if (n < 0) break;
    text.append(buf, static_cast<std::size_t>(n));
  }
  ::close(out[0]);
  for (std::size_t at = 0; (at = text.find(folder, at)) != std::string::npos; at += shown.size())
    text.replace(at, folder.size(), shown);
  std::cerr << text;
  int status = 0;
  while (::waitpid(pid, &status, 0) < 0 && errno == EINTR) {
  }
  end_here_if_signalled();
  if (!WIFEXITED(status) || WEXITSTATUS(status) != 0)
    throw Failure("--plots: the figure script " + script + " failed (" +
                  (WIFEXITED(status) ? "exit code " + std::to_string(WEXITSTATUS(status)) : std::string("killed")) +
                  ")");
}

void run(const ReportArgs& a) {
  if (a.csv && a.json) throw UsageError("--csv and --json exclude each other");
  if (a.speed_fidelity && a.json) throw UsageError("--speed-fidelity writes text or --csv, not --json");
  if (!(a.alpha > 0 && a.alpha <= 0.5)) throw UsageError("--alpha: " + exact_number(a.alpha) + ": expected a level in (0, 0.5]");
  remove_temporaries_on_signal();
  io::OutputGuard guard("report", a.force);
  read_archive(guard, a.archive);
  const std::string script = a.plots.empty() ? std::string() : plot_script();
  guard.input(script, "the figure script this command runs");
  if (!a.speed_csv.empty()) guard.output("--speed-csv", a.speed_csv);
  if (!a.plots.empty()) guard.output_folder("--plots", a.plots);
  const archive::ArchiveReader reader(a.archive);
  if (!reader.integrity_warning().empty()) std::cerr << reader.integrity_warning() << "\n";
  std::vector<archive::RunSummary> runs;
  for (const std::string& id : reader.run_ids()) runs.push_back(reader.summary(id));
  if (runs.empty()) throw UsageError(a.archive + ": the archive holds no runs");
  study::Report rep = study::build_report(runs, a.versus, a.alpha);
  for (std::string& w : study::recorded_budget_warnings(reader, runs)) rep.warnings.push_back(std::move(w));
  if (const std::string w = study::mixed_nodes_warning(runs); !w.empty()) std::cerr << w << "\n";
  if (a.csv || a.json)
    for (const std::string& w : rep.warnings) std::cerr << w << "\n";  // the text report prints them itself
  if (a.csv) study::write_report_csv(std::cout, rep);
  else if (a.json) study::write_report_json(std::cout, rep);
  else study::write_report_text(std::cout, rep);
  std::vector<study::SpeedFidelity> fidelity;
  if (a.speed_fidelity) {
    fidelity = study::speed_fidelity(reader);
    if (a.csv) {
      std::cout << "\n";
      study::write_speed_fidelity_csv(std::cout, fidelity);
    } else if (!a.json) {
      study::write_speed_fidelity_text(std::cout, fidelity);
    }
  }
  std::optional<study::SpeedProfiles> profiles;
  if (!a.speed_csv.empty() || !a.plots.empty()) {
    // The speed profiles of Fig. 5, by the one definition (core/speed_profile.hpp).
    profiles = study::speed_profiles(reader, a.ik, a.versus);
    if (!a.speed_csv.empty()) io::write_text_file_atomic(a.speed_csv, speed_table(*profiles), guard.existing());
    if (!a.csv && !a.json) study::write_speed_summary(std::cout, *profiles);
  }
  if (!a.plots.empty()) {
    std::error_code ec;
    std::filesystem::create_directories(a.plots, ec);
    if (ec) throw io::WriteError("--plots " + a.plots + ": cannot create the folder: " + ec.message());
    // The tables and the script's figures go to a private folder inside DIR first and are then
    // moved into place one by one, so a name planted in DIR (a symbolic link) is replaced, never
    // written through.
    const io::TemporaryFolder staging(a.plots);
    if (profiles->motions > 0) {
      const std::filesystem::path s(staging.path());
      io::write_text_file_atomic((s / "speed_profiles.csv").string(), speed_table(*profiles),
                                 io::ExistingOutput::kRefuse);
      std::ostringstream series;
      study::write_speed_series_csv(series, *profiles);
      io::write_text_file_atomic((s / "speed_series.csv").string(), series.str(), io::ExistingOutput::kRefuse);
    }
    if (!fidelity.empty()) {  // the speed Pareto figure's table (only with --speed-fidelity: it reads every synthesis)
      std::ostringstream table;
      study::write_speed_fidelity_csv(table, fidelity);
      io::write_text_file_atomic((std::filesystem::path(staging.path()) / "speed_fidelity.csv").string(), table.str(),
                                 io::ExistingOutput::kRefuse);
    }
    if (!rep.rankings.empty()) {  // the critical-difference figure's table
      std::ostringstream ranks;
      study::write_report_csv(ranks, rep);
      io::write_text_file_atomic((std::filesystem::path(staging.path()) / "report.csv").string(), ranks.str(),
                                 io::ExistingOutput::kRefuse);
    }
    run_plot_script(script, a, staging.path(), a.plots);
    // Every file the script wrote is checked like any output, then moved into place.
    std::vector<std::pair<std::string, std::string>> moves;
    for (const auto& entry : std::filesystem::directory_iterator(staging.path())) {
      if (!entry.is_regular_file(ec) || entry.is_symlink(ec)) continue;
      const std::string to = (std::filesystem::path(a.plots) / entry.path().filename()).string();
      guard.output_allowing_existing("--plots", to);
      moves.emplace_back(entry.path().string(), to);
    }
    std::sort(moves.begin(), moves.end());
    for (const auto& [from, to] : moves) io::move_file_into_place(from, to, guard.existing());
  }
}

}  // namespace

void add_report_command(CLI::App& app) {
  auto args = std::make_shared<ReportArgs>();
  CLI::App* cmd = app.add_subcommand("report", "Distances per model and optimiser, and the paper's reductions");
  cmd->add_option("archive", args->archive, "Archive (.h5) or its .runs folder")->required();
  cmd->add_flag("--csv", args->csv, "CSV on standard output");
  cmd->add_flag("--json", args->json, "JSON on standard output");
  cmd->add_option("--versus", args->versus, "Model that raw SA is compared with (tables and figures)")
      ->capture_default_str();
  cmd->add_option("--alpha", args->alpha,
                  "Level at which Holm-corrected p-values are called significant, and of the critical difference, "
                  "in (0, 0.5] (intervals stay 95%)")
      ->capture_default_str();
  cmd->add_option("--ik", args->ik, "Optimiser of the speed profiles and the model figures")->capture_default_str();
  cmd->add_option("--speed-csv", args->speed_csv,
                  "Write the hand speed profile table (correlation with the captured profile, reach peaks) as CSV");
  cmd->add_flag("--speed-fidelity", args->speed_fidelity,
                "Also the speed-profile figures of every model: peak time and speed errors, correlation with the "
                "captured profile, mean speed error (reads every run's syntheses; text or --csv); with --plots also "
                "speed_fidelity.csv and the Pareto figure fig9_speed_pareto.png");
  cmd->add_option("--plots", args->plots, "Also write PNG figures into this folder (needs python3-h5py, matplotlib)");
  add_force_flag(*cmd, args->force);
  cmd->callback([args] { run(*args); });
}

}  // namespace synergy::cli
