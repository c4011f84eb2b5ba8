// synergy report: the paper's tables from an archive, as text, CSV or JSON; figures with --plots.
#include <spawn.h>
#include <sys/wait.h>
#include <unistd.h>

#include <cerrno>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <iostream>
#include <sstream>
#include <string>
#include <vector>

#include "apps/cli_common.hpp"
#include <synergy/core/errors.hpp>
#include <synergy/io/text_file.hpp>
#include <synergy/study/report.hpp>

extern char** environ;

namespace synergy::cli {
namespace {

struct ReportArgs {
  std::string archive;
  bool csv = false, json = false;
  std::string versus = "SC";
  std::string ik = "JT";
  std::string plots;
  std::string speed_csv;
  bool speed_fidelity = false;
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

void run(const ReportArgs& a) {
  if (a.csv && a.json) throw UsageError("--csv and --json exclude each other");
  if (a.speed_fidelity && a.json) throw UsageError("--speed-fidelity writes text or --csv, not --json");
  const archive::ArchiveReader reader(a.archive);
  if (!reader.integrity_warning().empty()) std::cerr << reader.integrity_warning() << "\n";
  std::vector<archive::RunSummary> runs;
  for (const std::string& id : reader.run_ids()) runs.push_back(reader.summary(id));
  if (runs.empty()) throw UsageError(a.archive + ": the archive holds no runs");
  const study::Report rep = study::build_report(runs, a.versus);
  if (const std::string w = study::mixed_nodes_warning(runs); !w.empty()) std::cerr << w << "\n";
  if (a.csv || a.json)
    for (const std::string& w : rep.warnings) std::cerr << w << "\n";  // the text report prints them itself
  if (a.csv) study::write_report_csv(std::cout, rep);
  else if (a.json) study::write_report_json(std::cout, rep);
  else study::write_report_text(std::cout, rep);
  if (a.speed_fidelity) {
    const std::vector<study::SpeedFidelity> rows = study::speed_fidelity(reader);
    if (a.csv) {
      std::cout << "\n";
      study::write_speed_fidelity_csv(std::cout, rows);
    } else if (!a.json) {
      study::write_speed_fidelity_text(std::cout, rows);
    }
  }
  if (!a.speed_csv.empty() || !a.plots.empty()) {
    // The speed profiles of Fig. 5, by the one definition (core/speed_profile.hpp).
    const study::SpeedProfiles profiles = study::speed_profiles(reader, a.ik, a.versus);
    const auto write = [](const std::string& path, const auto& writer) {
      std::ostringstream text;
      writer(text);
      io::write_text_file_atomic(path, text.str());
    };
    if (!a.speed_csv.empty())
      write(a.speed_csv, [&](std::ostream& o) { study::write_speed_table_csv(o, profiles); });
    if (!a.plots.empty() && profiles.motions > 0) {
      std::filesystem::create_directories(a.plots);
      write((std::filesystem::path(a.plots) / "speed_profiles.csv").string(),
            [&](std::ostream& o) { study::write_speed_table_csv(o, profiles); });
      write((std::filesystem::path(a.plots) / "speed_series.csv").string(),
            [&](std::ostream& o) { study::write_speed_series_csv(o, profiles); });
    }
    if (!a.csv && !a.json) study::write_speed_summary(std::cout, profiles);
  }
  if (!a.plots.empty()) {
    const std::string script = plot_script();
    // No shell: the script and its arguments go to posix_spawn as a vector, so no archive or
    // folder name is ever interpreted.
    const std::vector<std::string> args{"/usr/bin/python3", script, a.archive, a.plots, "--versus", a.versus, "--ik", a.ik};
    std::vector<char*> argv;
    for (const std::string& arg : args) argv.push_back(const_cast<char*>(arg.c_str()));
    argv.push_back(nullptr);
    std::cout.flush();
    // The script's messages go to standard error: standard output is the report (maybe --csv).
    posix_spawn_file_actions_t actions;
    posix_spawn_file_actions_init(&actions);
    posix_spawn_file_actions_adddup2(&actions, STDERR_FILENO, STDOUT_FILENO);
    pid_t pid = 0;
    const int rc = ::posix_spawn(&pid, argv[0], &actions, nullptr, argv.data(), environ);
    posix_spawn_file_actions_destroy(&actions);
    if (rc != 0) throw Failure("--plots: cannot run /usr/bin/python3: " + std::string(std::strerror(rc)));
    int status = 0;
    while (::waitpid(pid, &status, 0) < 0 && errno == EINTR) {
    }
    if (!WIFEXITED(status) || WEXITSTATUS(status) != 0)
      throw Failure("--plots: the figure script " + script + " failed (" +
                    (WIFEXITED(status) ? "exit code " + std::to_string(WEXITSTATUS(status)) : std::string("killed")) + ")");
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
  cmd->add_option("--ik", args->ik, "Optimiser of the speed profiles and the model figures")->capture_default_str();
  cmd->add_option("--speed-csv", args->speed_csv,
                  "Write the hand speed profile table (correlation with the captured profile, reach peaks) as CSV");
  cmd->add_flag("--speed-fidelity", args->speed_fidelity,
                "Also the speed-profile figures of every model: peak time and speed errors, correlation with the "
                "captured profile, mean speed error (reads every run's syntheses; text or --csv)");
  cmd->add_option("--plots", args->plots, "Also write PNG figures into this folder (needs python3-h5py, matplotlib)");
  cmd->callback([args] { run(*args); });
}

}  // namespace synergy::cli
