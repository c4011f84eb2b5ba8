// The command line's numeric flags take the rules of their descriptions (core/arguments.hpp, the
// [fit] settings): refused before conversion, in one line naming the flag, exit 2; nothing written.
#include <filesystem>
#include <string>

#include <gtest/gtest.h>

#include "cli_support.hpp"

namespace synergy::testing {
namespace {

const std::string kStudy = std::string(SYNERGY_SOURCE_DIR) + "/datasets/studies/synthetic_quick.toml";
const std::string kMotion = std::string(SYNERGY_SOURCE_DIR) + "/datasets/synthetic_reaching/reaching.csv";

/// Exit 2, one line on stderr naming `flag` and containing `problem`.
void expect_refused(const std::string& args, const std::string& flag, const std::string& problem) {
  const CommandResult r = run_synergy(args);
  EXPECT_EQ(r.exit_code, 2) << args << ": " << r.err;
  EXPECT_EQ(r.err.rfind("synergy: " + flag + ": ", 0), 0u) << args << ": " << r.err;
  EXPECT_NE(r.err.find(problem), std::string::npos) << args << ": " << r.err;
  EXPECT_EQ(r.err.find('\n'), r.err.size() - 1) << "one line: " << r.err;
}

TEST(ArgumentsCli, SweepRefusesANegativeSeedInsteadOfWrappingIt) {
  expect_refused("sweep " + kStudy + " --dry-run --seeds -1", "--seeds", "-1: must be in [0, 9e+18]");
  expect_refused("sweep " + kStudy + " --dry-run --seeds 1,-1", "--seeds", "-1: must be in");
  expect_refused("sweep " + kStudy + " --dry-run --seeds 18446744073709551615", "--seeds", "must be in");
}

TEST(ArgumentsCli, SweepRefusesAnEmptySeedList) {
  expect_refused("sweep " + kStudy + " --dry-run --seeds ''", "--seeds", "empty");
  expect_refused("sweep " + kStudy + " --dry-run --seeds 1,,2", "--seeds", "empty");
  expect_refused("sweep " + kStudy + " --dry-run --seeds 1.5", "--seeds", "not an integer");
}

TEST(ArgumentsCli, SweepTakesAValidSeedList) {
  const CommandResult r = run_synergy("sweep " + kStudy + " --dry-run --seeds '3, 4'");
  ASSERT_EQ(r.exit_code, 0) << r.err;
  EXPECT_NE(r.out.find(".s3 "), std::string::npos) << r.out;
  EXPECT_NE(r.out.find(".s4 "), std::string::npos) << r.out;
}

TEST(ArgumentsCli, SweepChecksThreadsBudgetAndLimitAgainstTheirDescriptions) {
  expect_refused("sweep " + kStudy + " --dry-run --threads -5", "--threads", "must be in [0, 1024]");
  expect_refused("sweep " + kStudy + " --dry-run --budget 100.7", "--budget", "not an integer");
  expect_refused("sweep " + kStudy + " --dry-run --budget 1000000000000", "--budget", "must be in");
  expect_refused("sweep " + kStudy + " --dry-run --limit -1", "--limit", "must be in");
}

TEST(ArgumentsCli, FitRefusesANegativeSeedAndWritesNoArchive) {
  const std::string archive = std::string(::testing::TempDir()) + "arguments_cli_" + std::to_string(::getpid()) + ".h5";
  expect_refused("fit --motion " + kMotion + " --budget 20 --seed -1 --archive " + archive, "--seed",
                 "-1: must be in [0, 9e+18]");
  EXPECT_FALSE(std::filesystem::exists(archive));
  expect_refused("fit --motion " + kMotion + " --seed 1.5", "--seed", "not an integer");
  expect_refused("fit --motion " + kMotion + " --threads -1", "--threads", "must be in");
  expect_refused("fit --motion " + kMotion + " --population -3", "--population", "must be in");
  expect_refused("fit --motion " + kMotion + " --jt-gain nan", "--jt-gain", "not a finite number");
  expect_refused("fit --motion " + kMotion + " --jt-gain 1e", "--jt-gain", "not a number");
}

}  // namespace
}  // namespace synergy::testing
