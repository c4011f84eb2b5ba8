// Shared helpers of the synergy command-line tool: parsing lists, building the chain, errors.
// Every subcommand lives in its own cmd_*.cpp and registers itself through add_<name>_command.
#pragma once

#include <stdexcept>
#include <string>
#include <vector>

#include <CLI/CLI.hpp>

#include <synergy/core/chain.hpp>
#include <synergy/core/ik_optimiser.hpp>
#include <synergy/core/types.hpp>

namespace synergy::cli {

/// A usage or input error: printed as one line on stderr, exit code 2.
class UsageError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

/// "1.5,2,-3" → numbers; `what` names the option in errors.
std::vector<double> parse_list(const std::string& text, const std::string& what);

/// Chain options shared by every command that builds an arm.
struct ChainArgs {
  std::string chain_file;
  std::string lengths;  // "clavicle,upper_arm,forearm,hand"
  bool left = false;
  void add(CLI::App& app);
  Chain build() const;
};

/// IK optimiser options, one flag per IkOptions field.
struct IkArgs {
  std::string name = "JT";
  IkOptions options;
  void add(CLI::App& app);
};

/// Registration of each subcommand (defined in cmd_<name>.cpp).
void add_synthesize_command(CLI::App& app);
void add_archive_command(CLI::App& app);
void add_replay_command(CLI::App& app);
void add_inspect_command(CLI::App& app);
void add_convert_command(CLI::App& app);
void add_dataset_command(CLI::App& app);
void add_fit_command(CLI::App& app);
void add_sweep_command(CLI::App& app);
void add_report_command(CLI::App& app);
void add_export_command(CLI::App& app);

}  // namespace synergy::cli
