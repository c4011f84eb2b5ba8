// synergy: the command-line tool. Subcommands are defined in cmd_*.cpp. Every error prints one line
// on stderr; the exit code says which kind it was (docs/cli.md).
#include <iostream>

#include <synergy/build_info.hpp>

#include "apps/cli_common.hpp"
#include <synergy/core/errors.hpp>
#include <synergy/io/text_file.hpp>

int main(int argc, char** argv) {
  CLI::App app{"synergy: learn how people coordinate their arm joints, and reproduce it"};
  app.set_version_flag("--version", std::string("synergy ") + synergy::build_info::kVersion + " (" +
                                        synergy::build_info::kGitCommit +
                                        (synergy::build_info::kGitDirty ? ", modified" : "") + ")");
  app.require_subcommand(1);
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
  synergy::cli::add_options_command(app);
  // Exit codes (docs/cli.md): 0 success; 1 the command ran and failed; 2 bad input; 3 internal error.
  try {
    app.parse(argc, argv);
  } catch (const CLI::CallForHelp& e) {
    return app.exit(e);
  } catch (const CLI::CallForAllHelp& e) {
    return app.exit(e);
  } catch (const CLI::CallForVersion& e) {
    return app.exit(e);
  } catch (const CLI::ParseError& e) {
    std::cerr << "synergy: " << e.what() << " (run 'synergy --help')\n";
    return 2;
  } catch (const synergy::cli::UsageError& e) {
    std::cerr << "synergy: " << e.what() << "\n";
    return 2;
  } catch (const synergy::ChainError& e) {
    std::cerr << "synergy: " << e.what() << "\n";
    return 2;
  } catch (const synergy::io::IoError& e) {
    std::cerr << "synergy: " << e.what() << "\n";
    return 2;
  } catch (const synergy::InputError& e) {
    std::cerr << "synergy: " << e.what() << "\n";
    return 2;
  } catch (const synergy::Failure& e) {
    std::cerr << "synergy: " << e.what() << "\n";
    return 1;
  } catch (const std::exception& e) {
    std::cerr << "synergy: internal error: " << e.what() << " (a bug: please report it with the command line)\n";
    return 3;
  } catch (...) {
    std::cerr << "synergy: internal error: an unknown exception (a bug: please report it with the command line)\n";
    return 3;
  }
  return 0;
}
