// The data-root order (io/data_root.hpp) as the study reader applies it, the message of a source
// that is not found, and the message of a selection that selects nothing (io/empty_selection.hpp).
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <optional>
#include <string>

#include <gtest/gtest.h>

#include <synergy/core/errors.hpp>
#include <synergy/io/data_root.hpp>
#include <synergy/io/empty_selection.hpp>
#include <synergy/prep/synthetic_reaching.hpp>
#include <synergy/study/config.hpp>
#include <synergy/study/sources.hpp>

#include "tests/test_support.hpp"

namespace synergy::study {
namespace {

namespace fs = std::filesystem;

/// Sets (or, with nullopt, unsets) an environment variable for one test, restoring it after.
class EnvVar {
 public:
  EnvVar(const char* name, std::optional<std::string> value) : name_(name) {
    if (const char* old = std::getenv(name)) old_ = old;
    if (value) ::setenv(name, value->c_str(), 1);
    else ::unsetenv(name);
  }
  ~EnvVar() {
    if (old_) ::setenv(name_, old_->c_str(), 1);
    else ::unsetenv(name_);
  }
  EnvVar(const EnvVar&) = delete;
  EnvVar& operator=(const EnvVar&) = delete;

 private:
  const char* name_;
  std::optional<std::string> old_;
};

class DataRootStudy : public ::testing::Test {
 protected:
  void SetUp() override {
    dir_ = fs::path(::testing::TempDir()) / ("data_root_" + std::to_string(::getpid()) + "_" +
                                              ::testing::UnitTest::GetInstance()->current_test_info()->name());
    fs::remove_all(dir_);
    for (const char* d : {"study", "data", "elsewhere"}) fs::create_directories(dir_ / d);
    prep::SyntheticReachingOptions o;
    o.subjects = 1;
    std::ofstream out(dir_ / "data" / "reaching.csv");
    prep::write_synthetic_reaching_csv(out, prep::generate_synthetic_reaching(o), o);
  }
  void TearDown() override { fs::remove_all(dir_); }
  /// A study of data/reaching.csv whose [data] root is `root` (relative to the study's folder).
  std::string study(const std::string& extra = "", const std::string& root = "../data") {
    const fs::path p = dir_ / "study" / "s.toml";
    std::ofstream(p) << "[study]\nname = \"s\"\n[data]\nroot = \"" << root
                     << "\"\n[[sources]]\nformat = \"synthetic\"\npath = \"reaching.csv\"\n"
                     << extra;
    return p.string();
  }
  std::string abs(const fs::path& p) const { return fs::absolute(p).lexically_normal().string(); }
  fs::path dir_;
  EnvVar data_{"SYNERGY_DATA", std::nullopt};
  EnvVar mocap_{"SYNERGY_MOCAP_DIR", std::nullopt};
};

TEST_F(DataRootStudy, TheFirstGivenWinsFlagThenSynergyDataThenMocapDirThenTheStudy) {
  // Nothing set: the study's [data] root, relative to the study file.
  StudyConfig c = read_study(study(), io::data_root_override());
  EXPECT_EQ(c.data_root, abs(dir_ / "data"));
  EXPECT_EQ(c.data_root_origin, "[data] root");
  EXPECT_EQ(c.sources.at(0).path, abs(dir_ / "data" / "reaching.csv"));
  {
    // A variable stands in for a [data] root that is not there ...
    EnvVar mocap("SYNERGY_MOCAP_DIR", (dir_ / "elsewhere").string());
    c = read_study(study("", "../missing"), io::data_root_override());
    EXPECT_EQ(c.data_root, abs(dir_ / "elsewhere"));
    EXPECT_EQ(c.data_root_origin, "SYNERGY_MOCAP_DIR");
    // ... and never moves a study whose [data] root exists (the bundled synthetic set's).
    c = read_study(study(), io::data_root_override());
    EXPECT_EQ(c.data_root, abs(dir_ / "data"));
    EXPECT_EQ(c.data_root_origin, "[data] root");
    EnvVar data("SYNERGY_DATA", (dir_ / "data").string());
    const io::DataRoot both = io::data_root_override();
    EXPECT_EQ(both.path, abs(dir_ / "data"));
    EXPECT_EQ(both.origin, "SYNERGY_DATA");
    EXPECT_NE(both.warning.find("SYNERGY_DATA wins"), std::string::npos) << both.warning;
    c = read_study(study("", "../missing"), both);
    EXPECT_EQ(c.data_root_origin, "SYNERGY_DATA");
    EXPECT_EQ(c.sources.at(0).path, abs(dir_ / "data" / "reaching.csv"));
    // The flag beats both, and keeps the warning about them; it replaces an existing [data] root.
    const io::DataRoot flag = io::data_root_override((dir_ / "elsewhere").string());
    EXPECT_EQ(flag.path, abs(dir_ / "elsewhere"));
    EXPECT_EQ(flag.origin, "--data-root");
    EXPECT_FALSE(flag.warning.empty());
    c = read_study(study(), flag);
    EXPECT_EQ(c.data_root, abs(dir_ / "elsewhere"));
    EXPECT_EQ(c.data_root_origin, "--data-root");
    EXPECT_EQ(io::data_root_override("x", "data_root=").origin, "data_root=");
  }
  {
    // The same folder twice is no disagreement.
    EnvVar mocap("SYNERGY_MOCAP_DIR", (dir_ / "data").string());
    EnvVar data("SYNERGY_DATA", (dir_ / "data" / ".").string());
    EXPECT_EQ(io::data_root_override().warning, "");
  }
  // No [data] root: the study file's folder, also with a variable set.
  const fs::path bare = dir_ / "study" / "bare.toml";
  std::ofstream(bare) << "[study]\nname = \"b\"\n[[sources]]\nformat = \"synthetic\"\npath = \"r.csv\"\n";
  c = read_study(bare.string(), io::data_root_override());
  EXPECT_EQ(c.data_root, abs(dir_ / "study"));
  EXPECT_EQ(c.data_root_origin, "study folder");
  EnvVar data("SYNERGY_DATA", (dir_ / "elsewhere").string());
  EXPECT_EQ(read_study(bare.string(), io::data_root_override()).data_root_origin, "study folder");
}

TEST_F(DataRootStudy, AMissingSourceNamesTheRootTheVariableAndTheDownloadSteps) {
  EnvVar data("SYNERGY_DATA", (dir_ / "elsewhere").string());
  const StudyConfig c = read_study(study("", "../missing"), io::data_root_override());
  try {
    resolve_training_groups(c);
    FAIL() << "a missing source was read";
  } catch (const io::IoError& e) {
    const std::string m = e.what();
    // scripts/check_reports.sh skips missing data on the first part.
    for (const std::string& part : {std::string("not found (set [data] root or --data-root)"),
                                    std::string("SYNERGY_DATA=DIR"),
                                    "data root " + abs(dir_ / "elsewhere") + " (SYNERGY_DATA)",
                                    std::string("datasets/README.md")})
      EXPECT_NE(m.find(part), std::string::npos) << part << " missing in: " << m;
  }
}

TEST_F(DataRootStudy, AnEmptySelectionNamesTheKeyAndTheValuesPresent) {
  const StudyConfig c = read_study(study("subjects = [\"P01\"]\ntargets = [99]\n"), io::data_root_override());
  try {
    resolve_training_groups(c);
    FAIL() << "an empty selection was accepted";
  } catch (const io::IoError& e) {
    const std::string m = e.what();
    EXPECT_NE(m.find("the selection matches no motion; targets = [\"99\"]: no motion has this target; targets present: "
                     "1, 2, 3, 4, 5, 6, 7, 8, 9, 10, 11, 12"),
              std::string::npos)
        << m;
  }
  // The first key that empties it is named, not a later one.
  const StudyConfig s = read_study(study("subjects = [\"P09\", \"P10\"]\ntargets = [99]\n"), io::data_root_override());
  try {
    resolve_training_groups(s);
    FAIL() << "an empty selection was accepted";
  } catch (const io::IoError& e) {
    EXPECT_NE(std::string(e.what()).find("subjects = [\"P09\", \"P10\"]: no motion has any of these subjects; subjects "
                                         "present: P01"),
              std::string::npos)
        << e.what();
  }
}

TEST(EmptySelection, HugMpKindsListTheKindsPresent) {
  SYNERGY_REQUIRE_MOCAP("hug_mp/csv/S01_trajs.csv");
  io::SourceRequest r;
  r.path = (testing::mocap_dir() / "hug_mp" / "csv" / "S01_trajs.csv").string();
  r.select.kinds = {"rech"};
  ASSERT_TRUE(io::load_source_motions("hugmp", r).empty());
  const auto why = io::explain_empty_selection("hugmp", r);
  ASSERT_TRUE(why);
  EXPECT_EQ(why->key, "kinds");
  const std::string m = io::empty_selection_message(*why, "--kind rech");
  EXPECT_EQ(m.rfind("--kind rech: no motion has this kind; kinds present: ", 0), 0u) << m;
  EXPECT_NE(m.find("reach"), std::string::npos) << m;
  // A selection every key of which keeps some motion is not explained by one key.
  r.select.kinds = {"reach"};
  r.select.tasks = {4};
  EXPECT_FALSE(io::explain_empty_selection("hugmp", r)) << "nothing was empty";
}

}  // namespace
}  // namespace synergy::study
