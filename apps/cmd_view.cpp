// synergy view: one self-contained HTML page of an archive's runs (study/view.hpp), with the
// viewer's JavaScript bundle (viewer/, built by esbuild) inlined.
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <iostream>

#include "apps/cli_common.hpp"
#include <synergy/core/errors.hpp>
#include <synergy/archive/archive.hpp>
#include <synergy/io/text_file.hpp>
#include <synergy/study/view.hpp>

namespace synergy::cli {
namespace {

namespace fs = std::filesystem;

struct ViewArgs {
  std::string archive, out;
  std::vector<std::string> runs;
  study::ViewSelection select;
  bool force = false;
};

/// The viewer bundle synergy-viewer.js (find_shipped_file: $SYNERGY_VIEWER_DIR, the installed
/// share/synergy/viewer/, the build tree's viewer/): its path. Throws UsageError listing every
/// place looked and how to build it.
std::string viewer_bundle() {
  const ShippedFile f = find_shipped_file("SYNERGY_VIEWER_DIR", "synergy-viewer.js", SYNERGY_VIEWER_FROM_BINDIR,
                                          SYNERGY_BUILD_VIEWER_DIR);
  if (f.path.empty())
    throw UsageError("the viewer bundle synergy-viewer.js was not found (" + f.looked + ")" +
                     (f.from_env ? " ($SYNERGY_VIEWER_DIR)"
                                 : ": run scripts/setup-viewer.sh (Node.js and npm) and rebuild, or set SYNERGY_VIEWER_DIR"));
  return f.path;
}

void run(ViewArgs& a) {
  const std::string ext = fs::path(a.out).extension().string();
  if (ext != ".html" && ext != ".htm") throw UsageError("--out: '" + a.out + "': expected a .html file");
  remove_temporaries_on_signal();
  io::OutputGuard guard("view", a.force);
  read_archive(guard, a.archive);
  const std::string bundle_path = viewer_bundle();
  guard.input(bundle_path, "the viewer bundle this command reads");
  guard.output("--out", a.out);
  const std::string bundle = io::read_text_file(bundle_path);
  const archive::ArchiveReader reader(a.archive);
  if (!reader.integrity_warning().empty()) std::cerr << reader.integrity_warning() << "\n";
  a.select.runs = a.runs;
  const std::string title = fs::path(a.archive).filename().string();
  const study::ViewPage page = study::build_view_page(reader, title, a.select, bundle);
  io::write_text_file_atomic(a.out, page.html, guard.existing());
  std::printf("wrote %s: %d runs, %d syntheses, %d captured motions, %.2f MB (data %.2f MB, viewer %.2f MB)\n",
              a.out.c_str(), page.runs, page.syntheses, page.motions, static_cast<double>(page.html.size()) / 1e6,
              static_cast<double>(page.data_bytes) / 1e6, static_cast<double>(page.bundle_bytes) / 1e6);
}

}  // namespace

void add_view_command(CLI::App& app) {
  auto args = std::make_shared<ViewArgs>();
  CLI::App* cmd = app.add_subcommand(
      "view", "Write one self-contained HTML page to watch an archive's runs: captured against synthesised arms in 3-D, "
              "hand speed profiles, per-frame distance, two runs side by side");
  cmd->add_option("archive", args->archive, "Archive (.h5) or its .runs folder")->required();
  cmd->add_option("runs", args->runs, "Run ids to show (default: every run; see synergy archive list)");
  cmd->add_option("--out", args->out, "HTML file to write")->required();
  cmd->add_option("--model", args->select.models, "Only runs of these models (repeatable)");
  cmd->add_option("--ik", args->select.iks, "Only runs of these IK optimisers (repeatable)");
  cmd->add_option("--motion", args->select.motion, "Only the syntheses of this captured motion");
  cmd->add_option("--max-runs", args->select.max_runs, "Refuse a selection of more runs")
      ->check(CLI::PositiveNumber)
      ->capture_default_str();
  cmd->add_option("--max-mb", args->select.max_megabytes, "Refuse a page larger than this (MB)")
      ->check(CLI::PositiveNumber)
      ->capture_default_str();
  add_force_flag(*cmd, args->force);
  cmd->callback([args] { run(*args); });
}

}  // namespace synergy::cli
