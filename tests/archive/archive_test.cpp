#include <synergy/archive/archive.hpp>

#include <gtest/gtest.h>
#include <sys/wait.h>

#include <chrono>
#include <csignal>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <thread>

#include <functional>

#include <hdf5.h>

#include "archive_fixtures.hpp"
#include <synergy/archive/hdf5.hpp>
#include <synergy/archive/integrity.hpp>
#include <synergy/core/errors.hpp>
#include "tests/test_support.hpp"

namespace synergy::archive {
namespace {

using synergy::testing::TempDir;
namespace fs = std::filesystem;

// ---- the HDF5 layer ------------------------------------------------------------------------------

TEST(Hdf5, AttributesAndArraysRoundTripExactly) {
  TempDir dir("h5");
  const std::string path = dir.file("t.h5");
  const std::string big_text(50 * 1024, 'x');  // near the 60,000-byte limit of one string attribute
  std::vector<double> ramp(20000);
  for (size_t i = 0; i < ramp.size(); ++i) ramp[i] = 0.001 * static_cast<double>(i % 100);
  {
    h5::File f = h5::File::create(path);
    f.set_attr("text", "Θ₀ in radians");
    f.set_attr("big", big_text);
    EXPECT_THROW(f.set_attr("huge", std::string(60001, 'x')), h5::Hdf5Error);  // one header message at most
    EXPECT_THROW(f.set_attr("nul", std::string("a\0b", 3)), h5::Hdf5Error);
    f.set_attr("pi", 3.141592653589793);
    f.set_attr("tiny", 5e-324);
    f.set_attr("count", std::int64_t{-42});
    f.set_attr("seed", std::uint64_t{18446744073709551615u});
    f.set_attr("flag", true);
    f.set_attr("vec", std::vector<double>{1.0, -2.5});
    f.set_attr("empty_vec", std::vector<double>{});
    f.set_attr("pi", 3.0);                      // replacing an attribute keeps one copy with the new value
    const h5::Group g = f.create_group("a/b");  // intermediate groups are created
    const std::vector<double> m{1, 2, 3, 4, 5, 6};
    g.write_doubles("m23", m.data(), {2, 3}).set_attr("units", "m");
    g.write_doubles("c", m.data(), {1, 2, 3});
    g.write_doubles("ramp", ramp);
    g.write_doubles("none", std::vector<double>{});
    g.write_ints("ints", std::vector<std::int64_t>{-1, 0, 1LL << 40});
    g.write_strings("names", {"shoulder", "", "ελ"});
    f.close();
  }
  const h5::File f = h5::File::open_read(path);
  EXPECT_EQ(f.attr_string("text"), "Θ₀ in radians");
  EXPECT_EQ(f.attr_string("big"), big_text);
  EXPECT_EQ(f.attr_double("pi"), 3.0);
  EXPECT_EQ(f.attr_double("tiny"), 5e-324);
  EXPECT_EQ(f.attr_int("count"), -42);
  EXPECT_EQ(f.attr_uint("seed"), 18446744073709551615u);
  EXPECT_TRUE(f.attr_bool("flag"));
  EXPECT_EQ(f.attr_doubles("vec"), (std::vector<double>{1.0, -2.5}));
  EXPECT_TRUE(f.attr_doubles("empty_vec").empty());
  EXPECT_EQ(f.attr_names().size(), 9u);
  EXPECT_TRUE(f.has_group("a"));
  const h5::Group g = f.open_group("a").open_group("b");
  EXPECT_EQ(g.path(), "/a/b");
  EXPECT_EQ(g.children(), (std::vector<std::string>{"c", "ints", "m23", "names", "none", "ramp"}));
  const auto m23 = g.read_doubles("m23");
  EXPECT_EQ(m23.shape, (std::vector<size_t>{2, 3}));
  EXPECT_EQ(m23.data, (std::vector<double>{1, 2, 3, 4, 5, 6}));
  EXPECT_EQ(g.open_dataset("m23").attr_string("units"), "m");
  EXPECT_EQ(g.read_doubles("c").shape, (std::vector<size_t>{1, 2, 3}));
  EXPECT_EQ(g.read_doubles("ramp").data, ramp);
  EXPECT_TRUE(g.read_doubles("none").data.empty());
  EXPECT_EQ(g.read_ints("ints").data, (std::vector<std::int64_t>{-1, 0, 1LL << 40}));
  EXPECT_EQ(g.read_strings("names"), (std::vector<std::string>{"shoulder", "", "ελ"}));
  // 160 kB of repetitive doubles are chunked and deflated: the file is much smaller.
  EXPECT_LT(fs::file_size(path), 60'000u + big_text.size());
}

TEST(Hdf5, ErrorsNameTheFileTheObjectAndTheProblem) {
  TempDir dir("h5err");
  const std::string path = dir.file("t.h5");
  {
    h5::File f = h5::File::create(path);
    f.create_group("g").set_attr("s", "text");
    f.close();
  }
  EXPECT_THROW(h5::File::create(path), h5::Hdf5Error);  // exists, no overwrite
  const h5::File f = h5::File::open_read(path);
  try {
    (void)f.open_group("g").attr_double("missing");
    FAIL() << "no exception";
  } catch (const h5::Hdf5Error& e) {
    EXPECT_NE(std::string(e.what()).find(path + ":/g: missing attribute 'missing'"), std::string::npos) << e.what();
  }
  EXPECT_THROW((void)f.open_group("g").attr_double("s"), h5::Hdf5Error);  // a string is not a number
  EXPECT_THROW((void)f.open_group("nope"), h5::Hdf5Error);
  EXPECT_THROW((void)f.read_doubles("nope"), h5::Hdf5Error);
  EXPECT_THROW(f.create_group("x"), h5::Hdf5Error);  // read-only
  const std::string text = dir.file("not.h5");
  std::ofstream(text) << "not hdf5\n";
  EXPECT_FALSE(h5::is_hdf5_file(text));
  EXPECT_TRUE(h5::is_hdf5_file(path));
  EXPECT_THROW(h5::File::open_read(text), h5::Hdf5Error);
  EXPECT_THROW(h5::File::open_read(dir.file("absent.h5")), h5::Hdf5Error);
}

// ---- records -------------------------------------------------------------------------------------

TEST(RunRecord, ChainArraysRebuildTheSameChain) {
  ArmDimensions dims;
  dims.right = false;
  dims.upper_arm = 0.31;
  const Chain chain = default_arm_chain(dims);
  const ChainRecord r = chain_record(chain);
  EXPECT_EQ(r.dof_names.size(), 7u);
  EXPECT_EQ(r.text, format_chain(chain));
  const Chain back = rebuild_chain(r);
  EXPECT_EQ(format_chain(back), r.text);
  EXPECT_TRUE(synergy::testing::same_array(back.lower(), chain.lower()));
  EXPECT_TRUE(synergy::testing::same_array(back.upper(), chain.upper()));
  for (int k = 0; k < chain.num_dofs(); ++k) EXPECT_TRUE(synergy::testing::same_array(back.axis(k), chain.axis(k)));
  ChainRecord bad = r;
  bad.dof_joint[0] = 3;  // DoFs out of joint order
  EXPECT_THROW(rebuild_chain(bad), InputError);
  bad = r;
  bad.joint_roles[1] = "knee";
  EXPECT_THROW(rebuild_chain(bad), InputError);
}

TEST(RunRecord, ValidationNamesTheProblem) {
  RunRecord r = synergy::testing::real_run("ok-1", 0, 20, 3);
  EXPECT_EQ(validate(r), "");
  r.run_id = "a/b";
  EXPECT_NE(validate(r).find("'/'"), std::string::npos) << validate(r);
  r.run_id = ".hidden";
  EXPECT_NE(validate(r), "");
  r.run_id = "ok";
  r.cell.extra["seed"] = "3";
  EXPECT_NE(validate(r).find("clashes"), std::string::npos);
  r.cell.extra.erase("seed");
  r.parameter_names.pop_back();
  EXPECT_NE(validate(r).find("parameter_names"), std::string::npos);
  r = synergy::testing::real_run("ok-1", 0, 20, 3);
  r.syntheses[0].theta0.resize(3);
  EXPECT_NE(validate(r).find("theta0"), std::string::npos);
  TempDir dir("val");
  EXPECT_THROW(commit_run(dir.file("a.runs"), r, {}), io::IoError);
  EXPECT_TRUE(committed_run_ids(dir.file("a.runs")).empty());
}

TEST(Archive, CommittedRunReadsBackFieldByField) {
  TempDir dir("rt");
  const std::string archive = dir.file("study.h5");
  RunRecord run = synergy::testing::real_run("SC.DLS.annealer.m0.s1", 0);
  run.fingerprint = {std::string(64, 'a'), std::string(63, '0') + "9"};
  const ReferenceMotion captured{"captured-0", synergy::testing::captured_motion(0, 150)};
  Provenance p = current_provenance();
  p.study_file = "[study]\nname = \"t\"\n";
  p.resolved_config = "{\"seed\": 7}";
  p.master_seed = 7;
  commit_provenance(runs_folder(archive), p, synergy::testing::no_sync());
  commit_motion(runs_folder(archive), captured, synergy::testing::no_sync());
  commit_run(runs_folder(archive), run, synergy::testing::no_sync());
  EXPECT_EQ(committed_run_ids(runs_folder(archive)), std::vector<std::string>{run.run_id});
  EXPECT_EQ(committed_motion_ids(runs_folder(archive)), std::vector<std::string>{"captured-0"});

  // Readable before and after consolidation, with the same content.
  for (int pass = 0; pass < 2; ++pass) {
    SCOPED_TRACE(pass == 0 ? "from the folder" : "from the merged file");
    const ArchiveReader reader(archive);
    ASSERT_TRUE(reader.has_provenance());
    EXPECT_EQ(reader.provenance().study_file, p.study_file);
    EXPECT_EQ(reader.provenance().master_seed, 7u);
    EXPECT_EQ(reader.provenance().git_commit, p.git_commit);
    EXPECT_FALSE(reader.provenance().git_commit.empty());
    EXPECT_EQ(reader.run_ids(), std::vector<std::string>{run.run_id});
    synergy::testing::expect_same_run(reader.run(run.run_id), run);
    synergy::testing::expect_same_motion(reader.motion("captured-0").motion, captured.motion);
    const RunSummary s = reader.summary(run.run_id);
    EXPECT_EQ(s.cell.training_set, "captured-0");
    EXPECT_EQ(s.best_distance, run.best_distance);
    EXPECT_THROW((void)reader.run("absent"), io::IoError);
    if (pass == 0) {
      const MergeSummary m = merge_archive(archive, {}, synergy::testing::no_sync());
      EXPECT_EQ(m.runs, 1);
      EXPECT_EQ(m.motions, 1);
      EXPECT_TRUE(h5::is_hdf5_file(archive));
      fs::remove_all(runs_folder(archive));  // the merged file alone now holds everything
    }
  }
}

TEST(Archive, AnyOtherFolderIsNotReadAsAnEmptyArchive) {
  TempDir dir("not_archive");
  const auto expect_refused = [](const std::string& path) {
    try {
      const ArchiveReader reader(path);
      ADD_FAILURE() << path << " read as an archive of " << reader.run_ids().size() << " runs";
    } catch (const io::IoError& e) {
      EXPECT_EQ(std::string(e.what()),
                path + ": not an archive's runs folder (no provenance.h5, run-*.h5 or motion-*.h5 in it)");
    }
  };
  expect_refused(dir.path().string());
  std::ofstream(dir.file("notes.txt")) << "not a run\n";
  expect_refused(dir.path().string());
  EXPECT_THROW(ArchiveReader(dir.file("missing.h5")), io::IoError);
  // The runs folder of a study killed before its first commit is empty, and reads as empty.
  fs::create_directories(dir.file("killed.h5.runs"));
  EXPECT_TRUE(ArchiveReader(dir.file("killed.h5")).run_ids().empty());
  EXPECT_TRUE(ArchiveReader(dir.file("killed.h5.runs")).run_ids().empty());
  EXPECT_TRUE(ArchiveReader(dir.file("killed.h5.runs") + "/").run_ids().empty());
}

/// Recomputes a file's integrity record after an edit, as a deliberate forger would.
void reseal(const std::string& path) {
  std::vector<char> bytes = read_file_bytes(path);
  seal_image(bytes);
  std::ofstream(path, std::ios::binary | std::ios::trunc).write(bytes.data(), static_cast<std::streamsize>(bytes.size()));
}

/// A consolidated archive of one run and its motion, edited afterwards by `edit` (raw HDF5) and
/// resealed.
std::string edited_archive(const TempDir& dir, const std::string& name, const std::function<void(hid_t)>& edit) {
  const std::string archive = dir.file(name);
  commit_provenance(runs_folder(archive), current_provenance(), synergy::testing::no_sync());
  commit_motion(runs_folder(archive), {"captured-0", synergy::testing::captured_motion(0, 60)}, synergy::testing::no_sync());
  commit_run(runs_folder(archive), synergy::testing::real_run("SC.JT.annealer.m0.s1", 0, 60, 4), synergy::testing::no_sync());
  merge_archive(archive, {}, synergy::testing::no_sync());
  fs::remove_all(runs_folder(archive));
  const hid_t f = H5Fopen(archive.c_str(), H5F_ACC_RDWR, H5P_DEFAULT);
  EXPECT_GE(f, 0);
  edit(f);
  H5Fclose(f);
  reseal(archive);  // a consistent edit: the bytes reach the validation layer, not only the checksum
  return archive;
}

void set_string_attr(hid_t object, const char* name, const std::string& value) {
  H5Adelete(object, name);
  const hid_t type = H5Tcopy(H5T_C_S1);
  H5Tset_size(type, value.size());
  const hid_t space = H5Screate(H5S_SCALAR);
  const hid_t a = H5Acreate2(object, name, type, space, H5P_DEFAULT, H5P_DEFAULT);
  H5Awrite(a, type, value.data());
  H5Aclose(a);
  H5Sclose(space);
  H5Tclose(type);
}

/// An empty dataset of `dims` in place of `path` (HDF5 allocates no storage until written).
void replace_with_empty(hid_t file, const std::string& path, std::vector<hsize_t> dims) {
  H5Ldelete(file, path.c_str(), H5P_DEFAULT);
  const hid_t space = H5Screate_simple(static_cast<int>(dims.size()), dims.data(), nullptr);
  const hid_t d = H5Dcreate2(file, path.c_str(), H5T_NATIVE_DOUBLE, space, H5P_DEFAULT, H5P_DEFAULT, H5P_DEFAULT);
  EXPECT_GE(d, 0) << path;
  H5Dclose(d);
  H5Sclose(space);
}

template <typename F>
void expect_refusal(F f, const std::string& needle) {
  try {
    f();
    ADD_FAILURE() << "no error; expected one containing '" << needle << "'";
  } catch (const io::IoError& e) {
    const std::string m = e.what();
    EXPECT_NE(m.find(needle), std::string::npos) << m;
    EXPECT_EQ(m.find('\n'), std::string::npos) << m;
  }
}

TEST(Archive, EditedFilesThatDisagreeWithThemselvesAreRefused) {
  TempDir dir("edited");
  // A run whose run_id attribute does not name its group.
  std::string a = edited_archive(dir, "renamed.h5", [](hid_t f) {
    H5Lmove(f, "/runs/SC.JT.annealer.m0.s1", f, "/runs/other", H5P_DEFAULT, H5P_DEFAULT);
  });
  expect_refusal([&] { (void)ArchiveReader(a).run("other"); }, "run_id 'SC.JT.annealer.m0.s1' disagrees with its group's name 'other'");
  expect_refusal([&] { (void)ArchiveReader(a).summary("other"); }, "disagrees with its group's name");
  // A file that says it is something else.
  a = edited_archive(dir, "format.h5", [](hid_t f) { set_string_attr(f, "format", "other-format"); });
  expect_refusal([&] { ArchiveReader r(a); }, "format 'other-format' is not a synergy archive's");
}

TEST(Archive, DeclaredSizesAreCheckedBeforeAnythingIsRead) {
  TempDir dir("sizes");
  const auto timed = [](const std::function<void()>& f, const std::string& needle) {
    const auto t0 = std::chrono::steady_clock::now();
    expect_refusal(f, needle);
    EXPECT_LT(std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count(), 2.0) << needle;
  };
  // 50,000,000 frames of 5 points, declared in a 1 MB file: refused at once, nothing allocated.
  std::string a = edited_archive(dir, "frames.h5", [](hid_t f) {
    replace_with_empty(f, "/motions/captured-0/positions", {50'000'000, 5, 3});
  });
  timed([&] { (void)ArchiveReader(a).motion("captured-0"); }, "positions declare 50000000 frames, more than the limit of 10000000");
  EXPECT_LT(fs::file_size(a), 4'000'000u);
  // 2^31 frames in a synthesis.
  a = edited_archive(dir, "frames31.h5", [](hid_t f) {
    replace_with_empty(f, "/runs/SC.JT.annealer.m0.s1/syntheses/0/motion/positions", {hsize_t{1} << 31, 5, 3});
  });
  timed([&] { (void)ArchiveReader(a).run("SC.JT.annealer.m0.s1"); }, "positions declare 2147483648 frames");
  // Any dataset: a count over the reader's limit (or one that would overflow) is refused.
  a = edited_archive(dir, "params.h5", [](hid_t f) {
    replace_with_empty(f, "/runs/SC.JT.annealer.m0.s1/best_parameters", {hsize_t{1} << 40});
  });
  timed([&] { (void)ArchiveReader(a).summary("SC.JT.annealer.m0.s1"); }, "is larger than the reader's limit of 134217728 elements");
  a = edited_archive(dir, "overflow.h5", [](hid_t f) {
    replace_with_empty(f, "/runs/SC.JT.annealer.m0.s1/parameter_lower", {hsize_t{1} << 32, hsize_t{1} << 32, 16});
  });
  timed([&] { (void)ArchiveReader(a).run("SC.JT.annealer.m0.s1"); }, "4294967296 x 4294967296 x 16 is larger than the reader's limit");
  // Angles that disagree with the positions.
  a = edited_archive(dir, "angles.h5", [](hid_t f) {
    replace_with_empty(f, "/motions/captured-0/angles", {59, 7});
  });
  timed([&] { (void)ArchiveReader(a).motion("captured-0"); }, "angles must be frames × dofs (60 × at most 24)");
}

TEST(Archive, FailedRunIsStoredWithItsMessage) {
  TempDir dir("fail");
  RunRecord r;
  r.run_id = "SD.JT.de.m3.s2";
  r.cell = {"SD", "JT", "pagmo-de", "m3", 2, RunRole::Fit, {}, {}};
  r.status = RunStatus::Failed;
  r.message = "motion m3: frame 12 is not finite";
  r.model = "SD";
  r.ik = "JT";
  commit_run(dir.file("f.runs"), r, synergy::testing::no_sync());
  const ArchiveReader reader(dir.file("f.runs"));
  const RunRecord back = reader.run(r.run_id);
  EXPECT_EQ(back.status, RunStatus::Failed);
  EXPECT_EQ(back.message, r.message);
  EXPECT_TRUE(back.syntheses.empty());
  EXPECT_EQ(reader.summary(r.run_id).status, RunStatus::Failed);
}

// ---- replay ------------------------------------------------------------------------------------

TEST(RankCommitter, StreamsARunToTheWriterAndRefusesTheArchivesOwnFolder) {
  TempDir dir("rank");
  const std::string archive = dir.file("a.h5");
  const std::string runs = runs_folder(archive);
  // A rank's own folder that is, is inside or holds the archive's runs folder: refused, whatever
  // the spelling (a rank deletes its copies there once the writer holds them).
  std::filesystem::create_directories(runs);
  for (const std::string& bad : {runs, runs + "/", dir.file("./a.h5.runs"), runs + "/rank0", dir.path().string()})
    EXPECT_THROW(RankCommitter(archive, bad), io::IoError) << bad;
  // A folder of its own: the committed file's bytes go to the writer, which commits them, and the
  // rank's copy goes once released.
  const std::string own = dir.file("rank1");
  const RankCommitter rank(archive, own, synergy::testing::no_sync());
  const RunRecord run = synergy::testing::real_run("streamed", 0, 60, 10);
  const std::vector<char> bytes = rank.commit(run);
  ASSERT_FALSE(bytes.empty());
  EXPECT_TRUE(std::filesystem::exists(run_file(own, "streamed")));
  {
    ArchiveWriterOptions options;
    options.commit = synergy::testing::no_sync();
    ArchiveWriter writer(archive, current_provenance(), options);
    writer.adopt("streamed", bytes);
    EXPECT_THROW(writer.adopt("other", bytes), io::IoError) << "bytes of another run";
    rank.release("streamed");
    EXPECT_FALSE(std::filesystem::exists(run_file(own, "streamed")));
    writer.add_motion({"captured-0", synergy::testing::captured_motion(0, 60)});
    EXPECT_EQ(writer.finish().runs, 1);
  }
  EXPECT_EQ(ArchiveReader(archive).summary("streamed").best_distance, run.best_distance);
  // A rank on the shared folder commits in place and sends nothing.
  EXPECT_TRUE(RankCommitter(dir.file("b.h5")).commit(run).empty());
  EXPECT_TRUE(std::filesystem::exists(run_file(runs_folder(dir.file("b.h5")), "streamed")));
}

TEST(ArchiveWriter, WorkerThreadsFeedOneWriter) {
  TempDir dir("writer");
  const std::string archive = dir.file("w.h5");
  constexpr int kThreads = 4, kPerThread = 6;
  std::vector<RunRecord> expected;
  for (int i = 0; i < kThreads * kPerThread; ++i)
    expected.push_back(synergy::testing::real_run("run-" + std::to_string(100 + i), i % 4, 60, 10));
  {
    ArchiveWriterOptions options;
    options.commit = synergy::testing::no_sync();
    ArchiveWriter writer(archive, current_provenance(), options);
    std::vector<std::thread> workers;
    for (int t = 0; t < kThreads; ++t)
      workers.emplace_back([&, t] {
        for (int i = t; i < kThreads * kPerThread; i += kThreads) {
          writer.add_motion({"captured-" + std::to_string(i % 4), synergy::testing::captured_motion(i % 4, 60)});
          writer.submit(expected[static_cast<size_t>(i)]);
        }
      });
    for (auto& w : workers) w.join();
    const MergeSummary m = writer.finish();
    EXPECT_EQ(m.runs, kThreads * kPerThread);
    EXPECT_EQ(m.motions, 4);
    EXPECT_EQ(writer.stats().runs, kThreads * kPerThread);
    EXPECT_EQ(writer.stats().motions, 4);
    EXPECT_EQ(writer.committed_runs().size(), static_cast<size_t>(kThreads * kPerThread));
    EXPECT_THROW(writer.submit(expected[0]), std::logic_error);
    EXPECT_GT(writer.stats().stage_seconds, 0.0);  // a fresh archive: consolidated from the stage
  }
  {
    // What the stage consolidated is what the records were.
    const ArchiveReader staged(archive);
    ASSERT_EQ(staged.run_ids().size(), expected.size());
    for (const RunRecord& r : expected) synergy::testing::expect_same_run(staged.run(r.run_id), r);
    EXPECT_EQ(staged.motion_ids().size(), 4u);
  }
  // Merging again (the folder is kept) changes nothing and reports no duplicates.
  const MergeSummary remerged = merge_archive(archive, {}, synergy::testing::no_sync());
  EXPECT_EQ(remerged.runs, kThreads * kPerThread);
  EXPECT_EQ(remerged.duplicate_runs, 0);
  const ArchiveReader reader(archive);
  EXPECT_FALSE(reader.provenance().end_time.empty());
  ASSERT_EQ(reader.run_ids().size(), expected.size());
  for (const RunRecord& r : expected) synergy::testing::expect_same_run(reader.run(r.run_id), r);
  // A second study into the same output is refused unless it resumes.
  EXPECT_THROW(ArchiveWriter(archive, current_provenance(), {}), io::IoError);
  ArchiveWriterOptions resume;
  resume.resume = true;
  ArchiveWriter again(archive, current_provenance(), resume);
  EXPECT_EQ(again.committed_runs().size(), expected.size());
  EXPECT_TRUE(again.is_committed("run-100"));
}

TEST(ArchiveWriter, OneWriterPerArchiveAndTheLockDiesWithItsProcess) {
  TempDir dir("lock");
  const std::string archive = dir.file("l.h5");
  ArchiveWriterOptions options;
  options.commit = synergy::testing::no_sync();
  {
    ArchiveWriter first(archive, current_provenance(), options);
    ArchiveWriterOptions resume = options;
    resume.resume = true;
    try {
      ArchiveWriter second(archive, current_provenance(), resume);
      ADD_FAILURE() << "two writers on one archive";
    } catch (const Failure& e) {
      EXPECT_NE(std::string(e.what()).find("another process is writing this archive"), std::string::npos) << e.what();
    }
    EXPECT_THROW(ArchiveLock{archive}, Failure);  // archive merge takes the same lock
  }
  // A process killed while it holds the lock leaves nothing stuck.
  const pid_t child = fork();
  ASSERT_GE(child, 0);
  if (child == 0) {
    ArchiveLock held(archive);
    raise(SIGKILL);
  }
  int status = 0;
  waitpid(child, &status, 0);
  ASSERT_TRUE(WIFSIGNALED(status));
  EXPECT_NO_THROW(ArchiveLock{archive});
}

TEST(ArchiveLock, EveryNameOfAnArchiveLeadsToOneLock) {
  TempDir dir("lock_names");
  const std::string archive = dir.file("l.h5");
  // A link to the archive (which does not exist yet), and a path through a linked folder.
  std::filesystem::create_symlink("l.h5", dir.file("alias.h5"));
  std::filesystem::create_directory_symlink(dir.path(), dir.file("linked"));
  EXPECT_EQ(lock_file(dir.file("alias.h5")), lock_file(archive));
  EXPECT_EQ(lock_file(dir.file("linked") + "/l.h5"), lock_file(archive));
  ArchiveWriterOptions options;
  options.commit = synergy::testing::no_sync();
  {
    ArchiveWriter first(archive, current_provenance(), options);
    EXPECT_THROW(ArchiveLock{dir.file("alias.h5")}, Failure);
    EXPECT_THROW(ArchiveLock{dir.file("linked") + "/l.h5"}, Failure);
    ArchiveWriterOptions resume = options;
    resume.resume = true;
    EXPECT_THROW(ArchiveWriter(dir.file("alias.h5"), current_provenance(), resume), Failure);
  }
  // A writer through the link writes beside the archive, and the link stays a link.
  {
    ArchiveWriterOptions resume = options;
    resume.resume = true;
    ArchiveWriter through(dir.file("alias.h5"), current_provenance(), resume);
    EXPECT_EQ(through.folder(), archive + ".runs");
    through.submit(synergy::testing::real_run("r1", 0, 20, 2));
    through.finish();
  }
  EXPECT_TRUE(std::filesystem::is_symlink(dir.file("alias.h5")));
  EXPECT_TRUE(std::filesystem::is_regular_file(archive));
  EXPECT_FALSE(std::filesystem::exists(archive + ".lock")) << "the lock file outlived its writer";
}

TEST(ArchiveLock, ARemovedOrReplacedLockFileStopsItsHolder) {
  TempDir dir("lock_removed");
  const std::string archive = dir.file("l.h5");
  ArchiveWriterOptions options;
  options.commit = synergy::testing::no_sync();
  for (const bool replace : {false, true}) {
    std::filesystem::remove_all(archive + ".runs");
    ArchiveWriter writer(archive, current_provenance(), options);
    writer.submit(synergy::testing::real_run("before", 0, 20, 2));
    writer.flush();
    std::filesystem::remove(lock_file(archive));
    if (replace) std::ofstream(lock_file(archive)) << "";
    // A second writer can now lock the new file; the first must not write beside it.
    const ArchiveLock second(archive);
    try {
      writer.submit(synergy::testing::real_run("after", 0, 20, 2));
      writer.flush();
      ADD_FAILURE() << "the writer went on after its lock file was " << (replace ? "replaced" : "removed");
    } catch (const Failure& e) {
      EXPECT_NE(std::string(e.what()).find("was removed or replaced while this process wrote the archive"),
                std::string::npos)
          << e.what();
    }
    EXPECT_EQ(committed_run_ids(archive + ".runs"), std::vector<std::string>{"before"});
  }
}

TEST(ArchiveWriter, RunsThatVanishBeforeConsolidationAreAFailureNotASuccess) {
  // Another process cleared ARCHIVE.runs/ while a sweep ran: finish() must not report the runs as
  // stored when the consolidated archive lacks them.
  TempDir dir("vanish");
  const std::string archive = dir.file("v.h5");
  ArchiveWriterOptions options;
  options.commit = synergy::testing::no_sync();
  ArchiveWriter writer(archive, current_provenance(), options);
  writer.add_motion({"captured-0", synergy::testing::captured_motion(0, 60)});
  for (int i = 0; i < 3; ++i) writer.submit(synergy::testing::real_run("gone-" + std::to_string(i), 0, 60, 2));
  writer.flush();
  for (int i = 0; i < 2; ++i) fs::remove(run_file(writer.folder(), "gone-" + std::to_string(i)));
  try {
    writer.finish();
    ADD_FAILURE() << "finish() succeeded without 2 of its runs";
  } catch (const Failure& e) {
    EXPECT_NE(std::string(e.what()).find("2 committed runs missing from the consolidated archive (first: gone-0)"),
              std::string::npos)
        << e.what();
  }
}

TEST(ArchiveWriter, InvalidRecordsAreRejectedAtSubmit) {
  TempDir dir("inv");
  ArchiveWriter writer(dir.file("i.h5"), current_provenance(), {});
  RunRecord r = synergy::testing::real_run("bad id", 0, 20, 2);
  EXPECT_THROW(writer.submit(r), io::IoError);
  r.run_id = "good";
  writer.submit(r);
  writer.flush();
  EXPECT_TRUE(writer.is_committed("good"));
}

TEST(Archive, MergeCombinesFoldersFromSeveralMachines) {
  TempDir dir("merge");
  const std::string archive = dir.file("study.h5");
  // Two "machines" each committed part of the study into their own folders.
  const std::string a = dir.file("machine-a.runs"), b = dir.file("machine-b.runs");
  Provenance pa = current_provenance();
  pa.host = "machine-a";
  pa.master_seed = 11;
  commit_provenance(a, pa, synergy::testing::no_sync());
  Provenance pb = pa;
  pb.host = "machine-b";
  commit_provenance(b, pb, synergy::testing::no_sync());
  for (int i = 0; i < 3; ++i)
    commit_run(a, synergy::testing::real_run("a" + std::to_string(i), i, 40, 4), synergy::testing::no_sync());
  for (int i = 0; i < 2; ++i)
    commit_run(b, synergy::testing::real_run("b" + std::to_string(i), i, 40, 4), synergy::testing::no_sync());
  commit_run(b, synergy::testing::real_run("a0", 0, 40, 4), synergy::testing::no_sync());  // the same run done twice
  commit_motion(a, {"captured-0", synergy::testing::captured_motion(0, 40)}, synergy::testing::no_sync());
  commit_motion(b, {"captured-0", synergy::testing::captured_motion(0, 40)}, synergy::testing::no_sync());
  EXPECT_THROW(merge_archive(archive, {}), io::IoError);  // nothing there yet
  MergeSummary m = merge_archive(archive, {a, b}, synergy::testing::no_sync());
  EXPECT_EQ(m.runs, 5);
  EXPECT_EQ(m.motions, 1);
  EXPECT_EQ(m.duplicate_runs, 1);
  {
    const ArchiveReader reader(archive);
    EXPECT_EQ(reader.run_ids(), (std::vector<std::string>{"a0", "a1", "a2", "b0", "b1"}));
    EXPECT_EQ(reader.provenance().host, "machine-a");
    synergy::testing::expect_same_run(reader.run("b1"), synergy::testing::real_run("b1", 1, 40, 4));
  }
  // Merging again adds to what the archive holds.
  const std::string c = dir.file("machine-c.runs");
  commit_run(c, synergy::testing::real_run("c0", 3, 40, 4), synergy::testing::no_sync());
  m = merge_archive(archive, {c}, synergy::testing::no_sync());
  EXPECT_EQ(m.runs, 6);
  EXPECT_EQ(ArchiveReader(archive).run_ids().size(), 6u);
}

TEST(Archive, StaleTemporariesOfDeadProcessesAreRemoved) {
  TempDir dir("stale");
  const std::string folder = dir.file("s.runs");
  commit_run(folder, synergy::testing::real_run("x", 0, 20, 2), synergy::testing::no_sync());
  char host[256] = {};
  gethostname(host, sizeof host - 1);
  // pid 2^22 + 1 is above Linux's default pid_max, so no live process has it.
  const std::string stale = folder + "/.tmp~" + host + "~4194305~0~run-y.h5";
  const std::string live = folder + "/.tmp~" + host + "~1~0~run-z.h5";  // init is alive
  std::ofstream(stale) << "partial";
  std::ofstream(live) << "partial";
  EXPECT_EQ(committed_run_ids(folder), std::vector<std::string>{"x"});  // temporaries are never runs
  EXPECT_EQ(remove_stale_temporaries(folder), 1);
  EXPECT_FALSE(fs::exists(stale));
  EXPECT_TRUE(fs::exists(live));
}

// Figures for the report: bytes per run and time to commit one run (with fsync), printed.
TEST(Archive, SizeAndCommitTimePerRun) {
  TempDir dir("figures");
  const std::string folder = dir.file("f.runs");
  // A typical fit: a 3 s captured motion at 100 Hz, 7 DoFs, 200 generations.
  const RunRecord run = synergy::testing::real_run("fig", 0, 300, 200);
  constexpr int kRuns = 10;
  const auto t0 = std::chrono::steady_clock::now();
  for (int i = 0; i < kRuns; ++i) {
    RunRecord r = run;
    r.run_id = "fig-" + std::to_string(i);
    commit_run(folder, r);
  }
  const double per_run = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count() / kRuns;
  const auto bytes = fs::file_size(folder + "/run-fig-0.h5");
  commit_provenance(folder, current_provenance());
  const std::string archive = dir.file("f.h5");
  const MergeSummary m = merge_archive(archive, {folder});
  const double merged_per_run = static_cast<double>(fs::file_size(archive)) / kRuns;
  std::cout << "[figures] per-run file " << bytes << " B, merged archive " << merged_per_run << " B/run, commit "
            << per_run * 1e3 << " ms/run (fsync on), merge " << m.seconds * 1e3 << " ms for " << kRuns << " runs\n";
  EXPECT_LT(bytes, 200'000u);
  EXPECT_EQ(m.runs, kRuns);
}

}  // namespace
}  // namespace synergy::archive

namespace synergy::archive {
namespace {

// A distributed sweep's pieces (cluster/, docs/cluster.md): a run file committed by another
// rank's bytes, adopted runs, the CPU of every run, and the cluster's provenance.
TEST(ArchiveCluster, RunBytesFromAnotherRankAreCheckedThenCommitted) {
  synergy::testing::TempDir dir("bytes");
  RunRecord run = synergy::testing::real_run("SC.JT.anneal.m0.s1", 0);
  run.rank = 3;
  run.cpu = "Test CPU @ 1 GHz";
  const std::string local = dir.file("rank3");
  commit_run(local, run, synergy::testing::no_sync());
  const std::vector<char> bytes = read_file_bytes(run_file(local, run.run_id));
  const std::string archive = dir.file("a.h5");
  // The wrong id, or bytes that are no run file, are refused and leave nothing behind.
  EXPECT_THROW(commit_run_bytes(runs_folder(archive), "other.run", bytes, synergy::testing::no_sync()), io::IoError);
  std::vector<char> garbage(bytes.begin(), bytes.begin() + static_cast<std::ptrdiff_t>(bytes.size() / 2));
  EXPECT_THROW(commit_run_bytes(runs_folder(archive), run.run_id, garbage, synergy::testing::no_sync()), io::IoError);
  EXPECT_TRUE(committed_run_ids(runs_folder(archive)).empty());
  EXPECT_EQ(std::distance(fs::directory_iterator(runs_folder(archive)), fs::directory_iterator{}), 0);
  commit_run_bytes(runs_folder(archive), run.run_id, bytes, synergy::testing::no_sync());
  {
    ArchiveWriterOptions o;
    o.resume = true;
    o.commit = synergy::testing::no_sync();
    ArchiveWriter w(archive, current_provenance(), o);
    EXPECT_THROW(w.adopt("never.committed"), io::IoError);
    w.adopt(run.run_id);
    w.set_cluster(4, {"node2", "node1"});
    w.set_cluster(2, {"node3"});  // a resume on fewer ranks keeps every host and the largest count
    const MergeSummary m = w.finish();
    EXPECT_EQ(m.runs, 1);
  }
  const ArchiveReader reader(archive);
  EXPECT_EQ(reader.provenance().ranks, 4);
  EXPECT_EQ(reader.provenance().hosts, (std::vector<std::string>{"node1", "node2", "node3"}));
  const RunRecord back = reader.run(run.run_id);
  EXPECT_EQ(back.rank, 3);
  EXPECT_EQ(back.cpu, run.cpu);
  const RunSummary s = reader.summary(run.run_id);
  EXPECT_EQ(s.cpu, run.cpu);
  EXPECT_EQ(s.rank, 3);
}

TEST(ArchiveRun, ABatchedRunKeepsHowItWasEvaluatedAndABadValueIsRefused) {
  synergy::testing::TempDir dir("batched");
  RunRecord run = synergy::testing::real_run("SC.JT.anneal.m0.s1", 0, 60, 2);
  run.evaluation = "batched";
  run.simd_isa = "avx2";
  run.batch_lanes = 4;
  run.search_distance = run.best_distance + 1e-12;
  const std::string archive = dir.file("a.h5");
  {
    ArchiveWriterOptions o;
    o.commit = synergy::testing::no_sync();
    ArchiveWriter w(archive, current_provenance(), o);
    w.add_motion({"captured-0", synergy::testing::captured_motion(0, 60)});
    w.submit(run);
    w.finish();
  }
  const ArchiveReader reader(archive);
  synergy::testing::expect_same_run(reader.run(run.run_id), run);
  EXPECT_EQ(reader.summary(run.run_id).evaluation, "batched");
  // A batched run without its instruction set, or an evaluation nobody knows, is not written.
  RunRecord bad = run;
  bad.simd_isa.clear();
  EXPECT_NE(validate(bad).find("instruction set"), std::string::npos) << validate(bad);
  bad = run;
  bad.evaluation = "quantum";
  EXPECT_NE(validate(bad).find("evaluation 'quantum'"), std::string::npos) << validate(bad);
}

}  // namespace
}  // namespace synergy::archive
