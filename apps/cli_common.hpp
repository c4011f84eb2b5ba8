// Shared helpers of the synergy command-line tool: parsing lists, building the chain, errors.
// Every subcommand lives in its own cmd_*.cpp and registers itself through add_<name>_command.
#pragma once

#include <stdexcept>
#include <string>
#include <vector>

#include <CLI/CLI.hpp>
#include <functional>
#include <map>
#include <span>

#include <synergy/core/arguments.hpp>
#include <synergy/core/chain.hpp>
#include <synergy/core/errors.hpp>
#include <synergy/core/ik_optimiser.hpp>
#include <synergy/core/options.hpp>
#include <synergy/core/types.hpp>
#include <synergy/io/output_path.hpp>
#include <synergy/study/runner.hpp>

namespace synergy::cli {

/// A usage or input error: printed as one line on stderr, exit code 2 (an InputError).
class UsageError : public InputError {
 public:
  using InputError::InputError;
};

/// The one line an error prints after "synergy: ": what() for bad input and failures; for an
/// internal error (core/errors.hpp) it says so and asks for a report.
std::string error_line(const std::exception& e);

/// Ends the command with this exit code and no message (the message was printed elsewhere, e.g.
/// by MPI rank 0 for every rank).
struct ExitCode {
  int code;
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

/// One flag per described field of an options struct (core/options.hpp): --jt-gain for jt_gain,
/// help with the unit, the default shown, values checked against the field's range.
class OptionFlags {
 public:
  explicit OptionFlags(CLI::App& app) : app_(app) {}
  template <class D>
  void real(D& x, const OptionInfo& i) {
    add(i, app_.add_option(flag(i), x, help(i))->capture_default_str(), OptionType::Real);
  }
  template <class N>
  void integer(N& x, const OptionInfo& i) {
    add(i, app_.add_option(flag(i), x, help(i))->capture_default_str(), OptionType::Integer);
  }
  void boolean(bool& x, const OptionInfo& i) {
    app_.add_option(flag(i), x, help(i) + " (true or false)")->capture_default_str();
  }
  template <class E>
  void choice(E& x, const OptionInfo& i, std::span<const char* const> names) {
    std::map<std::string, E> map;
    for (std::size_t k = 0; k < names.size(); ++k) map[names[k]] = static_cast<E>(k);
    app_.add_option(flag(i), x, help(i))->transform(CLI::CheckedTransformer(map, CLI::ignore_case));
  }

 private:
  static std::string flag(const OptionInfo& i);
  static std::string help(const OptionInfo& i);
  static void add(const OptionInfo& i, CLI::Option* option, OptionType type);
  CLI::App& app_;
};

/// A flag's check against a described field (core/arguments.hpp check_argument_text), run on the
/// text before CLI11 converts it: no wrapped negative unsigned, no truncated fraction, no empty value.
CLI::Validator described_value(const OptionSpec& spec);
/// described_value for a RunArguments field (threads, limit, seed, …).
CLI::Validator described_argument(std::string_view name);

/// Adds a flag for every field of `options` a user may set.
template <class T>
void add_option_flags(CLI::App& app, T& options) {
  OptionFlags flags(app);
  describe_options(flags, options);
}

/// IK optimiser options, one flag per IkOptions field.
struct IkArgs {
  std::string name = "JT";
  IkOptions options;
  void add(CLI::App& app);
};

/// A file the tool ships beside itself (the figure script, the viewer bundle), looked for in the
/// first of: $ENV_VAR/NAME when the variable is set (and then only there: an explicit choice never
/// silently falls back to another copy); FROM_BINDIR/NAME relative to the running executable's
/// folder (the installed copy); TREE_DIR/NAME (the source or build tree of a tool run from its
/// build folder). `path` is empty when none exists; `looked` lists every place, comma-separated.
struct ShippedFile {
  std::string path;
  std::string looked;
  bool from_env = false;
};
ShippedFile find_shipped_file(const char* env_var, const std::string& name, const std::string& from_bindir,
                              const std::string& tree_dir);

/// --force on every command that writes files: an existing output is replaced (never an input).
void add_force_flag(CLI::App& app, bool& force);

/// Declares an archive the command reads, as `archive` names it (the file or its runs folder):
/// the file, ARCHIVE.runs/ with everything inside it, and ARCHIVE.lock are inputs of `guard`.
void read_archive(io::OutputGuard& guard, const std::string& archive);

/// Declares an archive the command writes through the archive writer (which itself refuses an
/// existing archive unless resuming): the archive, its runs folder and its lock may be none of
/// `guard`'s inputs.
void write_archive(io::OutputGuard& guard, const std::string& flag, const std::string& archive);

/// From here on SIGINT, SIGTERM and SIGHUP are taken by a thread that waits for them (sigwait):
/// it removes the temporary files of writes in progress (io::remove_temporaries_in_flight), then
/// ends the process by the same signal, so the exit status is the usual one. Call it first thing
/// in a command that writes files, before any thread starts (they inherit the blocked signals);
/// not in `sweep`, whose own handlers stop the runs (a second signal stops at once).
void remove_temporaries_on_signal();

/// While it lives, a signal taken by remove_temporaries_on_signal's thread is passed on to this
/// child process first (the figure script), which is given a moment to end, so it writes nothing
/// into a folder being removed.
class SignalChild {
 public:
  explicit SignalChild(int pid);
  ~SignalChild();
  SignalChild(const SignalChild&) = delete;
  SignalChild& operator=(const SignalChild&) = delete;
};

/// Where a signal was taken (remove_temporaries_on_signal), waits for its thread to end the process
/// instead of reporting what the signal caused (a child it killed) as an error of its own.
void end_here_if_signalled();

/// The progress of a sweep's runs on standard error, one format for `sweep` (local or MPI) and
/// `fit` (study::progress_line, each line "LABEL: …"): rewritten in place on a terminal (`tty`),
/// otherwise a line every 10 s and one at the end.
std::function<void(const study::SweepProgress&)> progress_printer(bool tty, const std::string& label);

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
void add_view_command(CLI::App& app);
void add_options_command(CLI::App& app);

}  // namespace synergy::cli
