#include "apps/cli_common.hpp"

#include <charconv>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <atomic>
#include <csignal>
#include <filesystem>
#include <memory>
#include <mutex>
#include <thread>

#include <pthread.h>
#include <sys/wait.h>
#include <signal.h>
#include <unistd.h>

#include <synergy/archive/archive_commit.hpp>
#include <synergy/archive/archive_lock.hpp>
#include <synergy/io/text_file.hpp>

namespace synergy::cli {

std::string error_line(const std::exception& e) {
  if (error_kind(e) != ErrorKind::Internal) return e.what();
  return std::string("internal error: ") + e.what() + " (a bug: please report it with the command line)";
}

std::vector<double> parse_list(const std::string& text, const std::string& what) {
  std::vector<double> values;
  size_t pos = 0;
  while (pos <= text.size()) {
    size_t comma = text.find(',', pos);
    if (comma == std::string::npos) comma = text.size();
    std::string item = text.substr(pos, comma - pos);
    while (!item.empty() && item.front() == ' ') item.erase(item.begin());
    while (!item.empty() && item.back() == ' ') item.pop_back();
    double v = 0.0;
    const auto [ptr, ec] = std::from_chars(item.data(), item.data() + item.size(), v);
    if (item.empty() || ec != std::errc() || ptr != item.data() + item.size() || !std::isfinite(v))
      throw UsageError(what + ": '" + item + "' is not a finite number (expected a comma-separated list)");
    values.push_back(v);
    pos = comma + 1;
  }
  return values;
}

void ChainArgs::add(CLI::App& app) {
  app.add_option("--chain", chain_file, "Chain file (synergy chain format); default: the paper's 7-DoF arm")
      ->check(CLI::ExistingFile);
  app.add_option("--arm-lengths", lengths,
                 "Default arm's segment lengths in metres: clavicle,upper_arm,forearm,hand (0.17,0.30,0.26,0.08)");
  app.add_flag("--left", left, "Default arm: left instead of right");
}

Chain ChainArgs::build() const {
  if (!chain_file.empty()) {
    if (!lengths.empty() || left) throw UsageError("--chain cannot be combined with --arm-lengths or --left");
    return parse_chain(io::read_text_file(chain_file, 1u << 20), chain_file);
  }
  ArmDimensions dims;
  dims.right = !left;
  if (!lengths.empty()) {
    const auto v = parse_list(lengths, "--arm-lengths");
    if (v.size() != 4) throw UsageError("--arm-lengths: expected 4 lengths, got " + std::to_string(v.size()));
    dims.clavicle = v[0];
    dims.upper_arm = v[1];
    dims.forearm = v[2];
    dims.hand = v[3];
  }
  if (const std::string e = dims.validate(); !e.empty()) throw UsageError("--arm-lengths: " + e);
  return default_arm_chain(dims);
}

std::string OptionFlags::flag(const OptionInfo& i) {
  std::string f = std::string("--") + i.name;
  for (char& c : f)
    if (c == '_') c = '-';
  return f;
}

std::string OptionFlags::help(const OptionInfo& i) {
  std::string h = i.help;
  if (*i.unit && std::string_view(i.unit) != "1") h += std::string(" (") + i.unit + ")";
  return h;
}

void OptionFlags::add(const OptionInfo& i, CLI::Option* option, OptionType type) {
  OptionSpec spec;
  spec.name = i.name;
  spec.type = type;
  spec.range = i.range;
  option->check(described_value(spec));
}

CLI::Validator described_value(const OptionSpec& spec) {
  return CLI::Validator(
      [spec](std::string& text) -> std::string {
        std::string e = check_argument_text(spec, text, spec.name);
        // CLI11 prefixes the flag: keep the problem after "name: ".
        if (e.rfind(spec.name + ": ", 0) == 0) e = e.substr(spec.name.size() + 2);
        return e;
      },
      spec.type == OptionType::Integer ? "INTEGER " + spec.range.text() : spec.range.text());
}

CLI::Validator described_argument(std::string_view name) { return described_value(argument_spec(name)); }

void IkArgs::add(CLI::App& app) {
  app.add_option("--ik", name, "IK optimiser: JT, NJT, SVD, DLS or a registered name")->capture_default_str();
  add_option_flags(app, options);
}

void add_force_flag(CLI::App& app, bool& force) {
  app.add_flag("--force", force,
               "Replace outputs that exist already (never a file this command reads, docs/cli.md \"Outputs\")");
}

void read_archive(io::OutputGuard& guard, const std::string& archive) {
  namespace fs = std::filesystem;
  std::error_code ec;
  std::string file = archive;
  if (fs::is_directory(archive, ec)) {
    // A runs folder named directly: the archive file beside it, if its name says which.
    guard.input_tree(archive, "the archive's runs folder");
    std::string name = archive;
    while (name.size() > 1 && name.back() == '/') name.pop_back();
    const std::string suffix = ".runs";
    if (name.size() <= suffix.size() || name.compare(name.size() - suffix.size(), suffix.size(), suffix) != 0) return;
    file = name.substr(0, name.size() - suffix.size());
  } else {
    guard.input_tree(archive::runs_folder(file), "the archive's runs folder");
  }
  // A link to the archive: its writer keeps the runs beside the link's target.
  if (const std::string target = archive::resolve_archive_path(file); target != file)
    guard.input_tree(archive::runs_folder(target), "the archive's runs folder");
  guard.input(file, "the archive this command reads");
  guard.input(archive::lock_file(file), "the archive's lock file");
}

void write_archive(io::OutputGuard& guard, const std::string& flag, const std::string& archive) {
  guard.output_allowing_existing(flag, archive);
  guard.output_allowing_existing(flag, archive::runs_folder(archive));
  if (const std::string target = archive::resolve_archive_path(archive); target != archive)
    guard.output_allowing_existing(flag, archive::runs_folder(target));
  guard.output_allowing_existing(flag, archive::lock_file(archive));
}

namespace {
std::atomic<int> signal_child{0};
std::atomic<bool> signal_taken{false};
}  // namespace

SignalChild::SignalChild(int pid) { signal_child = pid; }
SignalChild::~SignalChild() { signal_child = 0; }

void end_here_if_signalled() {
  if (!signal_taken.load()) return;
  for (;;) ::pause();  // the signal thread ends the process
}

void remove_temporaries_on_signal() {
  static std::once_flag once;
  std::call_once(once, [] {
    sigset_t set;
    sigemptyset(&set);
    for (const int s : {SIGINT, SIGTERM, SIGHUP}) sigaddset(&set, s);
    pthread_sigmask(SIG_BLOCK, &set, nullptr);
    std::thread([set] {
      int sig = 0;
      while (sigwait(&set, &sig) != 0) {
      }
      signal_taken = true;
      if (const int child = signal_child.load(); child > 0) {
        ::kill(child, sig);
        // Until it has ended (WNOWAIT: the command's thread reaps it), at most 2 s.
        for (int i = 0; i < 200; ++i) {
          siginfo_t info{};
          if (::waitid(P_PID, static_cast<id_t>(child), &info, WEXITED | WNOHANG | WNOWAIT) != 0 || info.si_pid != 0)
            break;
          ::usleep(10000);
        }
      }
      io::remove_temporaries_in_flight();
      std::signal(sig, SIG_DFL);
      sigset_t one;
      sigemptyset(&one);
      sigaddset(&one, sig);
      pthread_sigmask(SIG_UNBLOCK, &one, nullptr);
      ::raise(sig);  // the default action: the process ends by this signal
      ::_exit(128 + sig);
    }).detach();
  });
}

ShippedFile find_shipped_file(const char* env_var, const std::string& name, const std::string& from_bindir,
                              const std::string& tree_dir) {
  namespace fs = std::filesystem;
  ShippedFile out;
  const char* env = std::getenv(env_var);
  out.from_env = env && *env;
  std::vector<fs::path> candidates;
  if (out.from_env) {
    candidates.push_back(fs::path(env) / name);
  } else {
    std::error_code ec;
    const fs::path exe = fs::read_symlink("/proc/self/exe", ec);
    if (!ec) candidates.push_back((exe.parent_path() / from_bindir / name).lexically_normal());
    candidates.push_back(fs::path(tree_dir) / name);
  }
  for (const fs::path& c : candidates) {
    std::error_code ec;
    if (fs::is_regular_file(c, ec)) {
      out.path = c.string();
      return out;
    }
    out.looked += (out.looked.empty() ? "" : ", ") + c.string();
  }
  return out;
}

std::function<void(const study::SweepProgress&)> progress_printer(bool tty, const std::string& label) {
  auto last_plain = std::make_shared<double>(-1e9);
  return [tty, last_plain, label](const study::SweepProgress& p) {
    if (tty) {
      std::fprintf(stderr, "\r\033[K%s: %s", label.c_str(), study::progress_line(p).c_str());
      std::fflush(stderr);
    } else if (p.seconds - *last_plain >= 10.0 || p.done + p.skipped == p.total) {
      *last_plain = p.seconds;
      std::fprintf(stderr, "%s: %s\n", label.c_str(), study::progress_line(p).c_str());
    }
  };
}

}  // namespace synergy::cli
