// Runs the synergy executable as a user would and captures its exit code and output.
#pragma once

#include <array>
#include <cstdio>
#include <string>

#include <sys/wait.h>
#include <unistd.h>

namespace synergy::testing {

struct CommandResult {
  int exit_code = -1;
  std::string out;  ///< stdout
  std::string err;  ///< stderr
};

/// Runs `synergy ARGS` through the shell (arguments are passed verbatim, quote them yourself),
/// with `env` ("NAME=value …") prepended. A process killed by a signal has exit_code −1.
inline CommandResult run_synergy(const std::string& args, const std::string& env = "") {
  const std::string err_file = std::string(::testing::TempDir()) + "synergy_cli_stderr_" + std::to_string(::getpid()) + ".txt";
  const std::string cmd =
      "exec " + (env.empty() ? std::string() : "env " + env + " ") + std::string(SYNERGY_EXE) + " " + args + " 2>" + err_file;
  CommandResult r;
  FILE* pipe = ::popen(cmd.c_str(), "r");
  if (!pipe) return r;
  std::array<char, 4096> buf{};
  size_t n = 0;
  while ((n = std::fread(buf.data(), 1, buf.size(), pipe)) > 0) r.out.append(buf.data(), n);
  const int status = ::pclose(pipe);
  r.exit_code = WIFEXITED(status) ? WEXITSTATUS(status) : -1;
  if (FILE* f = std::fopen(err_file.c_str(), "rb")) {
    while ((n = std::fread(buf.data(), 1, buf.size(), f)) > 0) r.err.append(buf.data(), n);
    std::fclose(f);
  }
  return r;
}

}  // namespace synergy::testing
