// Study fingerprints (study/fingerprint.hpp, docs/archive.md "Fingerprints"): a resume never mixes
// runs made under other settings or from other captures, however the archive was tampered with.
#include <synergy/study/fingerprint.hpp>

#include <filesystem>
#include <fstream>
#include <sstream>

#include <gtest/gtest.h>

#include <synergy/archive/archive_commit.hpp>
#include <synergy/archive/archive_layout.hpp>
#include <synergy/archive/archive_reader.hpp>
#include <synergy/archive/integrity.hpp>
#include <synergy/io/sha256.hpp>
#include <synergy/prep/synthetic_reaching.hpp>
#include <synergy/study/sweep.hpp>

namespace synergy::study {
namespace {

namespace fs = std::filesystem;
namespace h5 = archive::h5;

class FingerprintFixture : public ::testing::Test {
 protected:
  void SetUp() override {
    dir_ = fs::path(::testing::TempDir()) / ("fingerprint_" + std::to_string(::getpid()) + "_" +
                                              ::testing::UnitTest::GetInstance()->current_test_info()->name());
    fs::remove_all(dir_);
    fs::create_directories(dir_);
    prep::SyntheticReachingOptions o;
    o.subjects = 1;
    std::ofstream out(dir_ / "reaching.csv");
    write_synthetic_reaching_csv(out, prep::generate_synthetic_reaching(o), o);
  }
  void TearDown() override { fs::remove_all(dir_); }

  StudyConfig study(const std::string& extra = "", const fs::path& folder = {}, const std::string& output = "out.h5") {
    const fs::path where = folder.empty() ? dir_ : folder;
    const std::string text = "[study]\nname = \"t\"\nseed = 5\noutput = \"" + output +
                             "\"\n[[sources]]\nformat = \"synthetic\"\npath = \"reaching.csv\"\ntargets = [1, 6]\n"
                             "[fit]\nbudget = 96\npopulation = 8\n[sweep]\nmodels = [\"SA\"]\n" + extra;
    std::ofstream(where / "study.toml") << text;
    return read_study((where / "study.toml").string());
  }
  static SweepResult sweep(const StudyConfig& s, bool resume = false, std::vector<std::string>* warnings = nullptr) {
    SweepOptions o;
    o.resume = resume;
    o.threads = 1;
    if (warnings) o.warning = [warnings](const std::string& w) { warnings->push_back(w); };
    return run_sweep(s, resolve_training_groups(s), o);
  }
  /// An interrupted study: its runs committed, no consolidated archive yet.
  void interrupt(const StudyConfig& s) { fs::remove(s.output); }
  std::string runs() const { return (dir_ / "out.h5.runs").string(); }
  std::string run_path(const std::string& id) const { return archive::run_file(runs(), id); }
  static std::string refusal(const StudyConfig& s) {
    try {
      sweep(s, true);
    } catch (const io::IoError& e) {
      return e.what();
    }
    return "(resumed)";
  }
  fs::path dir_;
};

TEST_F(FingerprintFixture, EveryRunCarriesItsFingerprintAndTheArchiveItsCaptures) {
  const StudyConfig s = study();
  sweep(s);
  const auto groups = resolve_training_groups(s);
  const archive::ArchiveReader reader(s.output);
  ASSERT_EQ(reader.run_ids().size(), 2u);
  for (const std::string& id : reader.run_ids()) {
    const archive::RunRecord r = reader.run(id);
    const TrainingGroup* group = nullptr;
    for (const TrainingGroup& g : groups)
      if (id.rfind(g.id + ".", 0) == 0) group = &g;
    ASSERT_NE(group, nullptr) << id;
    EXPECT_EQ(r.fingerprint, run_fingerprint(s, "anneal_adaptive", {group})) << id;
    // The run file's integrity record holds the same, where a resume reads it.
    EXPECT_EQ(archive::recorded_fingerprint(run_path(id)), r.fingerprint.text()) << id;
  }
  // Both groups read the same one file: the same data fingerprint, hashed from its bytes alone.
  const std::string bytes = io::read_text_file((dir_ / "reaching.csv").string());
  EXPECT_EQ(data_fingerprint({&groups[0]}), io::sha256_hex(io::sha256_hex(bytes) + "\n"));
  const std::vector<io::FileDigest> captures = reader.provenance().captures;
  ASSERT_EQ(captures.size(), 1u);
  EXPECT_EQ(captures[0].path, "reaching.csv");  // relative to the data root
  EXPECT_EQ(captures[0].sha256, io::sha256_hex(bytes));
  EXPECT_EQ(captures[0].bytes, bytes.size());
}

TEST_F(FingerprintFixture, SettingsFingerprintsIgnoreDefaultsWrittenOutAndUnusedSearchers) {
  const StudyConfig s = study();
  const std::string base = settings_fingerprint(s, "anneal_adaptive");
  EXPECT_EQ(settings_fingerprint(study("[searcher.anneal_adaptive]\ninitial_step = 0.05\n"), "anneal_adaptive"), base);
  EXPECT_EQ(settings_fingerprint(study("[searcher.anneal]\ninitial_step = 0.2\n"), "anneal_adaptive"), base);
  EXPECT_EQ(settings_fingerprint(study("[ik]\njt_gain = 18\n"), "anneal_adaptive"), base);
  EXPECT_NE(settings_fingerprint(study("[searcher.anneal_adaptive]\ninitial_step = 0.2\n"), "anneal_adaptive"), base);
  EXPECT_NE(settings_fingerprint(study("[ik]\njt_gain = 17\n"), "anneal_adaptive"), base);
  EXPECT_NE(settings_fingerprint(s, "anneal"), base);
  StudyConfig budget = s;
  budget.budget = 48;
  EXPECT_NE(settings_fingerprint(budget, "anneal_adaptive"), base);
}

TEST_F(FingerprintFixture, AResumeOverChangedCapturesIsRefusedNamingTheFile) {
  const StudyConfig s = study();
  sweep(s);
  interrupt(s);
  // A finished study as well, which a resume extends: only its consolidated archive.
  const StudyConfig full = study("", {}, "full.h5");
  sweep(full);
  fs::remove_all(full.output + ".runs");
  // One joint of one frame moved by 1 cm.
  std::ifstream in(dir_ / "reaching.csv");
  std::ostringstream edited;
  bool moved = false;
  for (std::string line; std::getline(in, line);) {
    if (!moved && line.rfind("P01,1,1,reach,5,", 0) == 0) {
      std::vector<std::string> fields;
      std::stringstream split(line);
      for (std::string f; std::getline(split, f, ',');) fields.push_back(f);
      fields.at(11) = std::to_string(std::stod(fields.at(11)) + 0.01);  // elbow_x
      line.clear();
      for (std::size_t i = 0; i < fields.size(); ++i) line += (i ? "," : "") + fields[i];
      moved = true;
    }
    edited << line << "\n";
  }
  in.close();
  ASSERT_TRUE(moved);
  std::ofstream(dir_ / "reaching.csv") << edited.str();
  const std::string why = refusal(s);
  EXPECT_NE(why.find("--resume would mix runs made from different data: reaching.csv: changed since the archive's runs"),
            std::string::npos)
      << why;
  // The consolidated archive is checked the same way.
  const std::string again = refusal(full);
  EXPECT_NE(again.find("reaching.csv: changed"), std::string::npos) << again;
}

TEST_F(FingerprintFixture, AMissingProvenanceIsRebuiltFromTheRunsNeverSkipped) {
  const StudyConfig s = study();
  sweep(s);
  interrupt(s);
  fs::remove(archive::provenance_file(runs()));
  // Another budget: its runs would differ from the committed ones; nothing tells but the runs.
  StudyConfig budget = s;
  budget.budget = 48;
  const std::string why = refusal(budget);
  EXPECT_NE(why.find("made under other run settings than this study's"), std::string::npos) << why;
  EXPECT_FALSE(fs::exists(archive::provenance_file(runs()))) << "a refused resume recorded a provenance";
  // The same study: every run checks out, the provenance is written again, nothing is re-run.
  const SweepResult r = sweep(s, true);
  EXPECT_EQ(r.progress.skipped, 2);
  EXPECT_EQ(r.progress.done, 0);
  EXPECT_EQ(archive::ArchiveReader(s.output).provenance().captures.size(), 1u);
}

TEST_F(FingerprintFixture, ARunFileOfAnotherStudyIsNotTakenAsCommitted) {
  const StudyConfig s = study();
  sweep(s);
  interrupt(s);
  // The same run ids in a study with another budget, written elsewhere.
  fs::create_directories(dir_ / "other");
  fs::copy_file(dir_ / "reaching.csv", dir_ / "other" / "reaching.csv");
  const StudyConfig other = study("", dir_ / "other");
  StudyConfig cheaper = other;
  cheaper.budget = 48;
  sweep(cheaper);
  const std::string id = archive::ArchiveReader(s.output + ".runs").run_ids().at(0);
  fs::copy_file(archive::run_file(cheaper.output + ".runs", id), run_path(id), fs::copy_options::overwrite_existing);
  const std::string why = refusal(s);
  EXPECT_NE(why.find(run_path(id) + ": committed under this run id, but made under other run settings"), std::string::npos)
      << why;
  // Refused as an extension too (another seed), and the refusal records nothing.
  StudyConfig more = s;
  more.seeds = {1, 2};
  const std::string again = refusal(more);
  EXPECT_NE(again.find("made under other run settings"), std::string::npos) << again;
  const std::string config =
      archive::read_provenance(h5::File::open_read(archive::provenance_file(runs()))).resolved_config;
  EXPECT_EQ(config.find("# resumed"), std::string::npos) << config;
}

TEST_F(FingerprintFixture, MovingTheDataIsNotAChange) {
  const StudyConfig s = study();
  sweep(s);
  interrupt(s);
  const fs::path moved = dir_ / "moved";
  fs::create_directories(moved);
  fs::copy_file(dir_ / "reaching.csv", moved / "reaching.csv");
  const SweepResult r = sweep(study("", moved, s.output), true);
  EXPECT_EQ(r.progress.skipped, 2);
}

TEST_F(FingerprintFixture, ArchivesWrittenBeforeFingerprintsResumeWithAWarning) {
  const StudyConfig s = study("seeds = [1, 2]\n");
  sweep(s);
  interrupt(s);
  // As an earlier version wrote them: runs without fingerprints, a provenance without captures.
  const std::vector<std::string> ids = archive::committed_run_ids(runs());
  ASSERT_EQ(ids.size(), 4u);
  archive::CommitOptions options;
  options.sync = false;
  for (const std::string& id : ids) {
    archive::RunRecord r = archive::read_run(h5::File::open_read(run_path(id)).open_group("runs"), id);
    r.fingerprint = {};
    commit_run(runs(), r, options);
    EXPECT_EQ(archive::recorded_fingerprint(run_path(id)), "");
  }
  archive::Provenance p = archive::read_provenance(h5::File::open_read(archive::provenance_file(runs())));
  p.captures.clear();
  commit_provenance(runs(), p, options);
  fs::remove(run_path(ids.back()));
  std::vector<std::string> warnings;
  const SweepResult r = sweep(s, true, &warnings);
  EXPECT_EQ(r.progress.skipped, 3);
  EXPECT_EQ(r.progress.done, 1);
  ASSERT_EQ(warnings.size(), 1u);
  EXPECT_NE(warnings[0].find("written before study fingerprints: 3 committed runs were resumed without checking"),
            std::string::npos)
      << warnings[0];
  // Without its provenance such a folder cannot be checked: refused, not resumed.
  interrupt(s);
  fs::remove(archive::provenance_file(runs()));
  for (const std::string& id : ids) {
    archive::RunRecord rr = archive::read_run(h5::File::open_read(run_path(id)).open_group("runs"), id);
    rr.fingerprint = {};
    commit_run(runs(), rr, options);
  }
  const std::string why = refusal(s);
  EXPECT_NE(why.find("provenance.h5: missing, and 4 committed runs carry no fingerprint"), std::string::npos) << why;
}

TEST_F(FingerprintFixture, ARefusedResumeLeavesNoLockFileOrRunsFolderBehind) {
  const StudyConfig s = study();
  sweep(s);
  fs::remove_all(runs());
  EXPECT_FALSE(fs::exists(s.output + ".lock")) << "the lock file outlived its sweep";
  StudyConfig budget = s;
  budget.budget = 48;
  const std::string why = refusal(budget);
  EXPECT_NE(why.find("--resume would mix runs made under different settings: fit.budget"), std::string::npos) << why;
  EXPECT_FALSE(fs::exists(runs())) << "the refused resume left a runs folder";
  EXPECT_FALSE(fs::exists(s.output + ".lock")) << "the refused resume left its lock file";
}

}  // namespace
}  // namespace synergy::study
