// synergy report: the paper's tables from an archive, as text, CSV or JSON; figures with --plots.
#include <cstdlib>
#include <filesystem>
#include <iostream>

#include "apps/cli_common.hpp"
#include <synergy/study/report.hpp>

namespace synergy::cli {
namespace {

struct ReportArgs {
  std::string archive;
  bool csv = false, json = false;
  std::string versus = "SC";
  std::string plots;
};

/// The figure script: beside the sources (SYNERGY_SCRIPTS_DIR at build time) or $SYNERGY_SCRIPTS_DIR.
std::string plot_script() {
  const char* env = std::getenv("SYNERGY_SCRIPTS_DIR");
  return (std::filesystem::path(env ? env : SYNERGY_SCRIPTS_DIR) / "plot_results.py").string();
}

void run(const ReportArgs& a) {
  if (a.csv && a.json) throw UsageError("--csv and --json exclude each other");
  const io::ArchiveReader reader(a.archive);
  std::vector<io::RunSummary> runs;
  for (const std::string& id : reader.run_ids()) runs.push_back(reader.summary(id));
  if (runs.empty()) throw UsageError(a.archive + ": the archive holds no runs");
  const study::Report rep = study::build_report(runs, a.versus);
  if (a.csv) study::write_report_csv(std::cout, rep);
  else if (a.json) study::write_report_json(std::cout, rep);
  else study::write_report_text(std::cout, rep);
  if (!a.plots.empty()) {
    const std::string script = plot_script();
    if (!std::filesystem::exists(script)) throw UsageError("--plots: figure script not found: " + script);
    const std::string cmd = "/usr/bin/python3 '" + script + "' '" + a.archive + "' '" + a.plots + "'";
    if (std::system(cmd.c_str()) != 0) throw std::runtime_error("figure script failed: " + cmd);
  }
}

}  // namespace

void add_report_command(CLI::App& app) {
  auto args = std::make_shared<ReportArgs>();
  CLI::App* cmd = app.add_subcommand("report", "Distances per model and optimiser, and the paper's reductions");
  cmd->add_option("archive", args->archive, "Archive (.h5) or its .runs folder")->required();
  cmd->add_flag("--csv", args->csv, "CSV on standard output");
  cmd->add_flag("--json", args->json, "JSON on standard output");
  cmd->add_option("--versus", args->versus, "Model that raw SA is compared with")->capture_default_str();
  cmd->add_option("--plots", args->plots, "Also write PNG figures into this folder (needs python3-h5py, matplotlib)");
  cmd->callback([args] { run(*args); });
}

}  // namespace synergy::cli
