// synergy: the command-line tool. Subcommands are defined in cmd_*.cpp. Every error prints one line
// on stderr; the exit code says which kind it was (docs/cli.md).
#include <cerrno>
#include <csignal>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <iostream>
#include <vector>

#include <synergy/build_info.hpp>

#include "apps/cli_common.hpp"
#include "apps/plugins.hpp"
#include <synergy/core/errors.hpp>

/// Parses and runs the command; returns its exit code (docs/cli.md).
static int run_command(CLI::App& app, int argc, char** argv);

namespace {

volatile std::sig_atomic_t pipe_closed = 0;
extern "C" void on_sigpipe(int) { pipe_closed = 1; }

/// Standard output is checked once, at the end: a full disk or a closed file (`> /dev/full`) is a
/// failure (exit 1) unless the command failed already; a reader that went away (`| head`) is a
/// normal end.
int checked_exit(int code) {
  std::cout.flush();
  const bool stream_failed = !std::cout;
  errno = 0;
  const bool flush_failed = std::fflush(stdout) != 0 || std::ferror(stdout);
  if (!stream_failed && !flush_failed) return code;
  if (pipe_closed || errno == EPIPE) return code;
  std::cerr << "synergy: cannot write standard output" << (errno ? std::string(": ") + std::strerror(errno) : "")
            << "\n";
  return code == 0 ? 1 : code;
}

}  // namespace

int main(int argc, char** argv) {
  // A reader that closes the pipe ends the output quietly (EPIPE noted), not with a signal.
  std::signal(SIGPIPE, on_sigpipe);
  // Plug-ins first (apps/plugins.hpp), so what they register is there when the commands are built.
  std::vector<char*> args(argv, argv + argc);
  try {
    for (const synergy::cli::PluginRequest& p :
         synergy::cli::take_plugin_requests(args, std::getenv("SYNERGY_PLUGINS")))
      synergy::cli::load_plugin(p);
  } catch (const std::exception& e) {
    std::cerr << "synergy: " << synergy::cli::error_line(e) << "\n";
    return synergy::exit_code(synergy::error_kind(e));
  }
  CLI::App app{"synergy: learn how people coordinate their arm joints, and reproduce it"};
  app.set_version_flag("--version", std::string("synergy ") + synergy::build_info::kVersion + " (" +
                                        synergy::build_info::kGitCommit +
                                        (synergy::build_info::kGitDirty ? ", modified" : "") + ")");
  app.require_subcommand(1);
  // Shown in --help; the leading ones are taken (and loaded) before parsing, so one seen here is misplaced.
  app.add_option_function<std::vector<std::string>>(
         "--plugin",
         [](const std::vector<std::string>&) {
           throw CLI::ValidationError("--plugin", "goes before everything else on the command line "
                                                  "(synergy --plugin LIB.so COMMAND …)");
         },
         "Load a plug-in LIB.so that registers models, IK optimisers, searchers or formats (docs/extending.md); "
         "repeatable, first on the command line; also SYNERGY_PLUGINS=LIB.so:LIB.so")
      ->type_name("LIB");
  synergy::cli::add_synthesize_command(app);
  synergy::cli::add_archive_command(app);
  synergy::cli::add_replay_command(app);
  synergy::cli::add_inspect_command(app);
  synergy::cli::add_convert_command(app);
  synergy::cli::add_dataset_command(app);
  synergy::cli::add_fit_command(app);
  synergy::cli::add_sweep_command(app);
  synergy::cli::add_report_command(app);
  synergy::cli::add_export_command(app);
  synergy::cli::add_view_command(app);
  synergy::cli::add_options_command(app);
  // Exit codes (docs/cli.md): 0 success; 1 the command ran and failed; 2 bad input; 3 internal error.
  return checked_exit(run_command(app, static_cast<int>(args.size()), args.data()));
}

static int run_command(CLI::App& app, int argc, char** argv) {
  try {
    app.parse(argc, argv);
  } catch (const CLI::CallForHelp& e) {
    return app.exit(e);
  } catch (const CLI::CallForAllHelp& e) {
    return app.exit(e);
  } catch (const CLI::CallForVersion& e) {
    return app.exit(e);
  } catch (const synergy::cli::ExitCode& e) {
    return e.code;
  } catch (const CLI::ParseError& e) {
    std::cerr << "synergy: " << e.what() << " (run 'synergy --help')\n";
    return 2;
  } catch (const std::exception& e) {
    // Every other error, the CLI's UsageError included: its kind says the exit code (core/errors.hpp).
    std::cerr << "synergy: " << synergy::cli::error_line(e) << "\n";
    return synergy::exit_code(synergy::error_kind(e));
  } catch (...) {
    std::cerr << "synergy: internal error: an unknown exception (a bug: please report it with the command line)\n";
    return 3;
  }
  return 0;
}
