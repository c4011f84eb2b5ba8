// Plug-ins of the synergy tool (apps/plugins.hpp, core/plugin.hpp): examples/downstream's model and
// searcher, built as a plug-in on synergy::plugin alone, fitted, replayed and reported by the tool;
// and the libraries and command lines the tool refuses, each with exit code 2 and the library's path.
#include <filesystem>
#include <fstream>
#include <string>

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include "cli_support.hpp"

namespace synergy::testing {
namespace {

namespace fs = std::filesystem;

const std::string kPlugin = SYNERGY_TEST_PLUGIN;
const std::string kData = std::string(SYNERGY_SOURCE_DIR) + "/datasets/synthetic_reaching/reaching.csv";

class PluginCli : public ::testing::Test {
 protected:
  void SetUp() override {
    dir_ = std::string(::testing::TempDir()) + "plugin_cli_" + std::to_string(::getpid());
    fs::remove_all(dir_);
    fs::create_directories(dir_);
  }
  void TearDown() override { fs::remove_all(dir_); }
  /// `synergy [--plugin kPlugin] fit` of the plug-in's model and searcher on two synthetic reaches
  /// into dir_/a.h5; returns the run id.
  std::string fit_plugin_model() {
    const CommandResult r = run_synergy("--plugin " + kPlugin + " fit --motion " + kData +
                                        " --limit 2 --model DownstreamRamp --searcher random_local --seed 3 "
                                        "--budget 120 --threads 1 --json --archive " + dir_ + "/a.h5");
    EXPECT_EQ(r.exit_code, 0) << r.err;
    if (r.exit_code != 0) return {};
    const nlohmann::json j = nlohmann::json::parse(r.out);
    EXPECT_EQ(j.at("model"), "DownstreamRamp") << r.out;
    EXPECT_EQ(j.at("searcher"), "random_local") << r.out;
    EXPECT_EQ(j.at("parameter_names"), nlohmann::json::array({"g", "T"})) << r.out;
    EXPECT_GT(j.at("evaluations").get<int>(), 0) << r.out;
    EXPECT_LE(j.at("evaluations").get<int>(), j.at("budget").get<int>()) << r.out;
    EXPECT_EQ(j.at("budget").get<int>(), 2 * 120) << r.out;  // per motion
    return j.at("run_id").get<std::string>();
  }
  std::string dir_;
};

/// `err` is one line that names `path` and contains `what`; the exit code is 2.
void expect_refused(const CommandResult& r, const std::string& path, const std::string& what) {
  EXPECT_EQ(r.exit_code, 2) << r.err;
  EXPECT_NE(r.err.find(path), std::string::npos) << r.err;
  EXPECT_NE(r.err.find(what), std::string::npos) << r.err;
  EXPECT_EQ(r.err.find('\n'), r.err.size() - 1) << r.err;
}

TEST_F(PluginCli, ItsModelIsFittedReplayedAndReported) {
  const std::string run = fit_plugin_model();
  ASSERT_FALSE(run.empty());
  EXPECT_NE(run.find("DownstreamRamp"), std::string::npos) << run;
  const std::string archive = dir_ + "/a.h5";

  // Without the plug-in the stock tool cannot recompute the run: the model is the plug-in's.
  const CommandResult without = run_synergy("replay " + archive + " " + run);
  EXPECT_EQ(without.exit_code, 2) << without.err;
  EXPECT_NE(without.err.find("unknown synergy model 'DownstreamRamp'"), std::string::npos) << without.err;

  // With it (the command line or the variable), bit for bit, the recomputed distance the stored one.
  for (const auto& [args, env] : {std::pair<std::string, std::string>{"--plugin " + kPlugin + " ", ""},
                                  {"", "SYNERGY_PLUGINS=" + kPlugin}}) {
    const CommandResult replay = run_synergy(args + "replay " + archive + " " + run + " --json", env);
    ASSERT_EQ(replay.exit_code, 0) << replay.err;
    const nlohmann::json j = nlohmann::json::parse(replay.out);
    EXPECT_TRUE(j.at("bit_identical").get<bool>()) << replay.out;
    ASSERT_EQ(j.at("syntheses").size(), 2u) << replay.out;
    for (const nlohmann::json& s : j.at("syntheses"))
      EXPECT_EQ(s.at("distance_m").get<double>(), s.at("stored_distance_m").get<double>()) << replay.out;
  }

  const CommandResult report = run_synergy("report " + archive + " --json", "SYNERGY_PLUGINS=" + kPlugin);
  ASSERT_EQ(report.exit_code, 0) << report.err;
  EXPECT_NE(report.out.find("DownstreamRamp"), std::string::npos) << report.out;
  EXPECT_NE(report.out.find("random_local"), std::string::npos) << report.out;
}

TEST_F(PluginCli, ItsSearcherIsListedWithItsOptions) {
  const CommandResult without = run_synergy("options");
  ASSERT_EQ(without.exit_code, 0) << without.err;
  EXPECT_EQ(without.out.find("[searcher.random_local]"), std::string::npos) << without.out;
  const CommandResult with = run_synergy("--plugin=" + kPlugin + " options");
  ASSERT_EQ(with.exit_code, 0) << with.err;
  EXPECT_NE(with.out.find("[searcher.random_local]: seeded random local search"), std::string::npos) << with.out;
  EXPECT_NE(with.out.find("per_generation"), std::string::npos) << with.out;
}

TEST_F(PluginCli, OneLibraryNamedTwiceRegistersOnce) {
  // The variable and the command line, and the command line twice: one library, loaded once.
  const CommandResult r =
      run_synergy("--plugin " + kPlugin + " --plugin " + kPlugin + " options",
                  "SYNERGY_PLUGINS=:" + kPlugin + ":");
  EXPECT_EQ(r.exit_code, 0) << r.err;
}

TEST_F(PluginCli, ANameAlreadyTakenIsRefused) {
  // A copy of the library is another library, which registers the same names again.
  const std::string copy = dir_ + "/copy_of_plugin.so";
  fs::copy_file(kPlugin, copy);
  const CommandResult r = run_synergy("--plugin " + kPlugin + " --plugin " + copy + " options");
  expect_refused(r, copy, "register_synergy_model: 'DownstreamRamp': already registered");
  EXPECT_EQ(r.err.find("plug-in " + kPlugin + ":"), std::string::npos) << r.err;
}

TEST_F(PluginCli, LibrariesThatAreNotPluginsAreRefused) {
  const std::string missing = dir_ + "/missing.so";
  expect_refused(run_synergy("--plugin " + missing + " options"), missing, "no such file");
  expect_refused(run_synergy("options", "SYNERGY_PLUGINS=" + missing), "SYNERGY_PLUGINS: plug-in " + missing,
                 "no such file");
  expect_refused(run_synergy("--plugin " + dir_ + " options"), dir_, "not a regular file");
  const std::string text = dir_ + "/text.so";
  std::ofstream(text) << "not a library\n";
  expect_refused(run_synergy("--plugin " + text + " options"), text, "cannot load it: ");
  expect_refused(run_synergy("--plugin " + std::string(SYNERGY_BAD_PLUGIN_NOT_PLUGIN) + " options"),
                 SYNERGY_BAD_PLUGIN_NOT_PLUGIN, "not a synergy plug-in (it exports no synergy_plugin_abi");
  expect_refused(run_synergy("--plugin " + std::string(SYNERGY_BAD_PLUGIN_NO_ENTRY) + " options"),
                 SYNERGY_BAD_PLUGIN_NO_ENTRY, "without its entry function synergy_plugin_register");
  // Both tags named: the library's and the tool's (which is the good plug-in's).
  const CommandResult abi = run_synergy("--plugin " + std::string(SYNERGY_BAD_PLUGIN_ABI) + " options");
  expect_refused(abi, SYNERGY_BAD_PLUGIN_ABI, "built for 'synergy 0.0.1, plugin interface 0', but this synergy is 'synergy ");
  EXPECT_NE(abi.err.find(", plugin interface 1, Eigen "), std::string::npos) << abi.err;
}

TEST_F(PluginCli, MisplacedOrEmptyPluginOptionsAreRefused) {
  const CommandResult bare = run_synergy("--plugin");
  EXPECT_EQ(bare.exit_code, 2);
  EXPECT_NE(bare.err.find("--plugin: needs a library path"), std::string::npos) << bare.err;
  const CommandResult empty = run_synergy("--plugin= options");
  EXPECT_EQ(empty.exit_code, 2);
  EXPECT_NE(empty.err.find("--plugin=: needs a library path"), std::string::npos) << empty.err;
  // After the subcommand it is not loaded, and says so instead of being ignored.
  const CommandResult after = run_synergy("options --plugin " + kPlugin);
  EXPECT_EQ(after.exit_code, 2) << after.err;
  EXPECT_NE(after.err.find("not expected: " + kPlugin + " --plugin"), std::string::npos) << after.err;
}

}  // namespace
}  // namespace synergy::testing
