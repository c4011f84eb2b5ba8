// The CLI's exit codes come from the one mapping of core/errors.hpp: its UsageError is bad input
// (exit 2), and a write that fails on good input (io::WriteError) is a failure (exit 1).
#include <array>
#include <cstdio>
#include <filesystem>
#include <string>

#include <gtest/gtest.h>
#include <sys/wait.h>

#include "apps/cli_common.hpp"
#include "cli_support.hpp"

namespace synergy {
namespace {

TEST(CliErrors, AUsageErrorIsBadInput) {
  const cli::UsageError e("--budget: 0: must be >= 1 evaluation");
  EXPECT_EQ(error_kind(e), ErrorKind::Input);
  EXPECT_EQ(exit_code(error_kind(e)), 2);
  const auto r = testing::run_synergy("sweep " + std::string(SYNERGY_SOURCE_DIR) +
                                      "/datasets/studies/synthetic_quick.toml --runs-dir /tmp/nowhere");
  EXPECT_EQ(r.exit_code, 2) << r.err;
  EXPECT_EQ(r.err, "synergy: --runs-dir: only with --mpi (each rank's local folder)\n");
}

TEST(CliErrors, AFailedWriteIsAFailureNotBadInput) {
  // No file may grow (ulimit -f 0; SIGXFSZ ignored, so write() fails with EFBIG): the good path's
  // write fails as on a full disk. stderr goes to the pipe, which the limit does not cover.
  const std::filesystem::path dir = std::filesystem::path(::testing::TempDir()) / "synergy_write_error";
  std::filesystem::remove_all(dir);
  std::filesystem::create_directories(dir);
  const std::string out = (dir / "reaching.csv").string();
  const std::string cmd = "/bin/sh -c \"trap '' XFSZ; ulimit -f 0; exec " + std::string(SYNERGY_EXE) +
                          " dataset generate --subjects 1 --out " + out + "\" 2>&1";
  FILE* pipe = ::popen(cmd.c_str(), "r");
  ASSERT_NE(pipe, nullptr);
  std::string err;
  std::array<char, 4096> buf{};
  for (size_t n; (n = std::fread(buf.data(), 1, buf.size(), pipe)) > 0;) err.append(buf.data(), n);
  const int status = ::pclose(pipe);
  ASSERT_TRUE(WIFEXITED(status)) << "status " << status << "\n" << err;
  EXPECT_EQ(WEXITSTATUS(status), 1) << err;
  EXPECT_EQ(err.rfind("synergy: " + out + ": write failed: ", 0), 0u) << err;
  EXPECT_EQ(err.find('\n'), err.size() - 1) << err;
  EXPECT_TRUE(std::filesystem::is_empty(dir)) << "the temporary file was left behind";
  std::filesystem::remove_all(dir);
}

}  // namespace
}  // namespace synergy
