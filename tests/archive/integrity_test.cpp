// Integrity of archive files (archive/integrity.hpp, docs/archive.md "Integrity"): the CRC-32C against
// published check values and an independent bit-wise implementation, sealed files that refuse any
// flipped bit, verified files that refuse variable-length strings unread, unverified files parsed
// in a forked child (a libhdf5 hang there is an error here), and writes that fail with ENOSPC.
#include <gtest/gtest.h>

#include <hdf5.h>

#include <cerrno>
#include <chrono>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <random>
#include <string>
#include <vector>

#include "archive_fixtures.hpp"
#include <synergy/archive/archive.hpp>
#include <synergy/archive/integrity.hpp>
#include "tests/test_support.hpp"

namespace synergy::archive {
namespace {

using synergy::testing::TempDir;
namespace fs = std::filesystem;

/// CRC-32C one bit at a time, straight from the polynomial (independent of the sliced tables).
std::uint32_t crc32c_bitwise(const std::vector<unsigned char>& data) {
  std::uint32_t c = 0xFFFFFFFFu;
  for (const unsigned char byte : data) {
    c ^= byte;
    for (int k = 0; k < 8; ++k) c = (c & 1u) ? (c >> 1) ^ 0x82F63B78u : c >> 1;
  }
  return ~c;
}

TEST(Integrity, Crc32cMatchesPublishedCheckValuesAndABitwiseReference) {
  // RFC 3720 (iSCSI), appendix B.4, and the common "123456789" check value.
  EXPECT_EQ(crc32c("123456789", 9), 0xE3069283u);
  EXPECT_EQ(crc32c("", 0), 0u);
  const std::vector<unsigned char> zeros(32, 0x00), ones(32, 0xFF);
  std::vector<unsigned char> up(32), down(32);
  for (int i = 0; i < 32; ++i) {
    up[static_cast<size_t>(i)] = static_cast<unsigned char>(i);
    down[static_cast<size_t>(i)] = static_cast<unsigned char>(31 - i);
  }
  EXPECT_EQ(crc32c(zeros.data(), zeros.size()), 0x8A9136AAu);
  EXPECT_EQ(crc32c(ones.data(), ones.size()), 0x62A8AB43u);
  EXPECT_EQ(crc32c(up.data(), up.size()), 0x46DD794Eu);
  EXPECT_EQ(crc32c(down.data(), down.size()), 0x113FDB5Cu);
  // Every length and alignment up to 100 bytes, and a continuation split anywhere.
  std::mt19937 rng(3);
  std::vector<unsigned char> data(1000);
  for (auto& b : data) b = static_cast<unsigned char>(rng());
  for (size_t offset = 0; offset < 8; ++offset)
    for (size_t n = 0; n <= 100; ++n) {
      const std::vector<unsigned char> part(data.begin() + static_cast<long>(offset),
                                            data.begin() + static_cast<long>(offset + n));
      ASSERT_EQ(crc32c(part.data(), part.size()), crc32c_bitwise(part)) << offset << " " << n;
    }
  for (size_t split : {0, 1, 7, 8, 9, 500, 999, 1000})
    EXPECT_EQ(crc32c(data.data() + split, data.size() - split, crc32c(data.data(), split)), crc32c_bitwise(data));
}

std::vector<char> bytes_of(const std::string& path) { return read_file_bytes(path); }
void put(const std::string& path, const std::vector<char>& bytes) {
  std::ofstream(path, std::ios::binary | std::ios::trunc).write(bytes.data(), static_cast<std::streamsize>(bytes.size()));
}

template <typename F>
std::string error_of(F f) {
  try {
    f();
  } catch (const std::exception& e) {
    return e.what();
  }
  return "(no error)";
}

TEST(Integrity, CommittedFilesAreSealedAndAnyFlippedBitIsRefused) {
  TempDir dir("sealed");
  const RunRecord run = synergy::testing::real_run("SC.JT.anneal.m0.s1", 0, 60, 4);
  commit_run(dir.path().string(), run, synergy::testing::no_sync());
  const std::string path = run_file(dir.path().string(), run.run_id);
  const std::vector<char> good = bytes_of(path);
  ASSERT_GT(good.size(), kIntegrityBlockBytes);
  EXPECT_EQ(std::string(good.data(), 20), "synergy-integrity 1\n");
  EXPECT_EQ(check_image(good).state, Integrity::kVerified);
  {
    const h5::File f = h5::File::open_read(path);
    EXPECT_TRUE(f.verified());
    EXPECT_TRUE(f.unverified_reason().empty());
    EXPECT_TRUE(f.open_group("runs").open_group(run.run_id).verified());  // carried to every object
  }
  // 300 single-bit flips anywhere after the block: each is seen, and the file is refused unread.
  std::mt19937 rng(11);
  std::uniform_int_distribution<size_t> where(kIntegrityBlockBytes, good.size() - 1);
  for (int k = 0; k < 300; ++k) {
    std::vector<char> bad = good;
    bad[where(rng)] ^= static_cast<char>(1 << (rng() % 8));
    const IntegrityCheck c = check_image(bad);
    ASSERT_EQ(c.state, Integrity::kStale) << k;
    EXPECT_NE(c.problem.find("its bytes changed since it was written: CRC-32C"), std::string::npos) << c.problem;
  }
  std::vector<char> bad = good;
  bad[good.size() / 2] ^= 4;
  put(path, bad);
  const std::string e = error_of([&] { (void)h5::File::open_read(path); });
  EXPECT_EQ(e.rfind(path + ": corrupt: its bytes changed since it was written: CRC-32C ", 0), 0u) << e;
  EXPECT_NE(error_of([&] { (void)ArchiveReader(dir.path().string()).run(run.run_id); }).find("corrupt"), std::string::npos);
  // Truncated, extended, or with a damaged record.
  put(path, std::vector<char>(good.begin(), good.end() - 100));
  EXPECT_NE(error_of([&] { (void)h5::File::open_read(path); }).find("where its integrity record says " +
                                                                   std::to_string(good.size()) + " (truncated or extended)"),
            std::string::npos);
  put(path, std::vector<char>(good.begin(), good.begin() + 100));
  EXPECT_NE(error_of([&] { (void)h5::File::open_read(path); }).find("inside its integrity record"), std::string::npos);
  bad = good;
  bad[25] = 'x';  // "bytes N" damaged
  put(path, bad);
  EXPECT_NE(error_of([&] { (void)h5::File::open_read(path); }).find("integrity record is malformed"), std::string::npos);
  // A forged record (recomputed): the bytes are verified again, exactly as written.
  bad = good;
  seal_image(bad);
  EXPECT_EQ(bad, good);
}

TEST(Integrity, ARunFilesRecordHoldsItsFingerprintForAResumeToReadAlone) {
  TempDir dir("fingerprint");
  RunRecord run = synergy::testing::real_run("SC.JT.anneal.m0.s1", 0, 60, 4);
  run.fingerprint = {std::string(64, 'e'), std::string(64, '7')};
  commit_run(dir.path().string(), run, synergy::testing::no_sync());
  const std::string path = run_file(dir.path().string(), run.run_id);
  const std::vector<char> good = bytes_of(path);
  const IntegrityCheck c = check_image(good);
  EXPECT_EQ(c.state, Integrity::kVerified);
  EXPECT_EQ(c.fingerprint, run.fingerprint.text());
  EXPECT_EQ(recorded_fingerprint(path), run.fingerprint.text());
  EXPECT_EQ(ArchiveReader(dir.path().string()).run(run.run_id).fingerprint, run.fingerprint);
  // A damaged fingerprint line makes a malformed record (the file is refused), and a file
  // without one (written before fingerprints) reads as no fingerprint.
  std::vector<char> bad = good;
  bad[std::string_view(good.data(), 512).find("fingerprint ") + 20] = 'X';
  EXPECT_NE(check_image(bad).problem.find("integrity record is malformed"), std::string::npos);
  put(path, bad);
  EXPECT_EQ(recorded_fingerprint(path), "");
  run.fingerprint = {};
  commit_run(dir.path().string(), run, synergy::testing::no_sync());
  EXPECT_EQ(recorded_fingerprint(path), "");
  EXPECT_TRUE(check_image(bytes_of(path)).fingerprint.empty());
  std::vector<char> image(1024, '\0');
  EXPECT_THROW(seal_image(image, "not a fingerprint"), io::IoError);
}

TEST(Integrity, VerifiedFilesRefuseVariableLengthStringsUnread) {
  TempDir dir("vlen");
  const std::string path = dir.file("v.h5");
  {
    h5::File f = h5::File::create_image(path);
    f.set_attr("fixed", "fine");
    f.write_strings("names", {"a", "bc"});
    // Variable-length strings written behind the layer's back, as format 1 and 2 stored them.
    const hid_t type = H5Tcopy(H5T_C_S1);
    H5Tset_size(type, H5T_VARIABLE);
    H5Tset_cset(type, H5T_CSET_UTF8);
    const hid_t space = H5Screate(H5S_SCALAR);
    const hid_t a = H5Acreate2(f.id(), "vlen", type, space, H5P_DEFAULT, H5P_DEFAULT);
    const char* text = "heap";
    H5Awrite(a, type, &text);
    H5Aclose(a);
    const hsize_t dims[1] = {1};
    const hid_t space1 = H5Screate_simple(1, dims, nullptr);
    const hid_t d = H5Dcreate2(f.id(), "vnames", type, space1, H5P_DEFAULT, H5P_DEFAULT, H5P_DEFAULT);
    H5Dwrite(d, type, H5S_ALL, H5S_ALL, H5P_DEFAULT, &text);
    H5Dclose(d);
    H5Sclose(space1);
    H5Sclose(space);
    H5Tclose(type);
    put(path, f.close_to_image());
  }
  {
    const h5::File f = h5::File::open_read(path);
    ASSERT_TRUE(f.verified());
    EXPECT_EQ(f.attr_string("fixed"), "fine");
    EXPECT_EQ(f.read_strings("names"), (std::vector<std::string>{"a", "bc"}));
    EXPECT_NE(error_of([&] { (void)f.attr_string("vlen"); }).find("is a variable-length string, which format 3 never stores"),
              std::string::npos);
    EXPECT_NE(error_of([&] { (void)f.read_strings("vnames"); }).find("variable-length strings"), std::string::npos);
  }
  // The same file with its record gone (as a file of format 1 or 2): probed, then read as it is.
  std::vector<char> bytes = bytes_of(path);
  std::fill(bytes.begin(), bytes.begin() + static_cast<long>(kIntegrityBlockBytes), '\0');
  put(path, bytes);
  const h5::File f = h5::File::open_read(path);
  EXPECT_FALSE(f.verified());
  EXPECT_EQ(f.unverified_reason(), "no integrity record");
  EXPECT_EQ(f.attr_string("vlen"), "heap");
  EXPECT_EQ(f.read_strings("vnames"), (std::vector<std::string>{"heap"}));
}

TEST(Integrity, UnverifiedFilesAreParsedInAChildFirst) {
  TempDir dir("probe");
  const std::string path = dir.file("legacy.h5");
  {
    h5::File f = h5::File::create(path);  // on disk, no record: like a file of format 1 or 2
    f.set_attr("format_version", 2);
    f.create_group("runs").write_doubles("x", std::vector<double>(5000, 1.5));
    f.close();
  }
  const std::vector<char> good = bytes_of(path);
  EXPECT_EQ(h5::probe_in_child(path, good), "");
  EXPECT_EQ(h5::File::open_read(path).open_group("runs").read_doubles("x").data.size(), 5000u);
  // A damaged file is refused with the child's error, in one line.
  std::vector<char> bad = good;
  std::fill(bad.begin() + 96, bad.begin() + 4096, '\x55');  // the metadata after the superblock
  const std::string e = h5::probe_in_child(path, bad);
  EXPECT_FALSE(e.empty());
  EXPECT_EQ(e.find('\n'), std::string::npos) << e;
  put(path, bad);
  EXPECT_THROW((void)h5::File::open_read(path), h5::Hdf5Error);
  // Not HDF5 at all.
  EXPECT_NE(h5::probe_in_child("t", std::vector<char>(4096, 'x')).find("cannot open the file"), std::string::npos);
}

TEST(Integrity, ALibhdf5HangOnAnUnverifiedFileIsAnErrorWithinTheLimit) {
  // A bit-flipped run file of format 1 (tests/io/data/corpus, found by scripts/mutate_archives.py)
  // on which libhdf5 1.10.8 loops forever: the child is killed at the limit.
  const std::string path = std::string(SYNERGY_SOURCE_DIR) + "/tests/io/data/corpus/hang-format1-run.h5";
  ASSERT_TRUE(fs::exists(path)) << path;
  const auto t0 = std::chrono::steady_clock::now();
  const std::string e = h5::probe_in_child(path, bytes_of(path), 1.0);
  const double s = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  EXPECT_EQ(e, "libhdf5 did not finish reading it within 1 s (corrupt file?)");
  EXPECT_LT(s, 5.0);
}

TEST(Integrity, ALibhdf5CrashOnAnUnverifiedFileIsAnError) {
  // A bit-flipped run file of format 1 on which libhdf5 1.10.8 dies of SIGSEGV (tests/io/data/corpus).
  const std::string corpus = std::string(SYNERGY_SOURCE_DIR) + "/tests/io/data/corpus/";
  const std::string path = corpus + "crash-format1-run.h5";
  ASSERT_TRUE(fs::exists(path)) << path;
  const std::string e = h5::probe_in_child(path, bytes_of(path));
  // A signal in a release build; a sanitizer's report (exit 1) in an instrumented one.
  EXPECT_TRUE(e.rfind("libhdf5 crashed reading it (signal ", 0) == 0 || e.rfind("libhdf5 failed reading it", 0) == 0) << e;
  EXPECT_NE(error_of([&] { (void)h5::File::open_read(path); }).find(path + ": libhdf5 "), std::string::npos);
  // Read as a run of an archive, it is one error naming the file.
  TempDir dir("crash");
  const std::string folder = dir.file("a.h5.runs");
  fs::create_directories(folder);
  commit_provenance(folder, current_provenance(), synergy::testing::no_sync());
  fs::copy_file(path, folder + "/run-P01_trial12_target12.SC.JT.anneal.s1.h5");
  const ArchiveReader reader(folder);
  EXPECT_EQ(reader.run_ids(), (std::vector<std::string>{"P01_trial12_target12.SC.JT.anneal.s1"}));
  EXPECT_THROW((void)reader.run("P01_trial12_target12.SC.JT.anneal.s1"), h5::Hdf5Error);
  const std::string m = error_of([&] { merge_archive(dir.file("a.h5"), {}, synergy::testing::no_sync()); });
  EXPECT_NE(m.find("run-P01_trial12_target12.SC.JT.anneal.s1.h5: libhdf5 "), std::string::npos) << m;
  EXPECT_FALSE(fs::exists(dir.file("a.h5")));
}

TEST(Integrity, AResealedFileDeclaringAHugeNumberTypeIsRefusedAtOnce) {
  // Bit flips in a format 3 run file, its record recomputed (scripts/mutate_archives.py, seed 1,
  // case 1111): an integer type of 2^31 + 8 bytes, for which libhdf5 would allocate and convert
  // 2 GB, taking seconds to tens of seconds, before it refused.
  const std::string path = std::string(SYNERGY_SOURCE_DIR) + "/tests/io/data/corpus/huge-number-resealed-run.h5";
  ASSERT_TRUE(fs::exists(path)) << path;
  TempDir dir("huge");
  const std::string folder = dir.file("a.h5.runs");
  fs::create_directories(folder);
  fs::copy_file(path, folder + "/run-P01_trial1_target1.SA.JT.anneal.s1.h5");
  EXPECT_EQ(check_image(bytes_of(path)).state, Integrity::kVerified);
  const auto t0 = std::chrono::steady_clock::now();
  const std::string e = error_of([&] { (void)ArchiveReader(folder).run("P01_trial1_target1.SA.JT.anneal.s1"); });
  EXPECT_NE(e.find("/history/evaluations: a number of 2147483656 bytes (corrupt file?)"), std::string::npos) << e;
  EXPECT_LT(std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count(), 1.0);
}

TEST(Integrity, ADiskThatFillsUpFailsTheCommitAndLeavesNothingBehind) {
  TempDir dir("enospc");
  const std::string folder = dir.file("a.h5.runs");
  const RunRecord a = synergy::testing::real_run("SA.JT.anneal.m0.s1", 0, 40, 2);
  const RunRecord b = synergy::testing::real_run("SB.JT.anneal.m0.s1", 0, 40, 2);
  set_archive_write_failure("run", 2, ENOSPC);  // the second run file, and every one after it
  commit_run(folder, a, synergy::testing::no_sync());
  const std::string e = error_of([&] { commit_run(folder, b, synergy::testing::no_sync()); });
  EXPECT_NE(e.find(": cannot write "), std::string::npos) << e;
  EXPECT_NE(e.find(std::strerror(ENOSPC)), std::string::npos) << e;
  EXPECT_THROW(commit_run(folder, b, synergy::testing::no_sync()), io::WriteError);  // still full
  set_archive_write_failure("run", 0, 0);
  EXPECT_EQ(committed_run_ids(folder), (std::vector<std::string>{a.run_id}));
  for (const auto& entry : fs::directory_iterator(folder))
    EXPECT_NE(entry.path().filename().string().rfind(".tmp~", 0), 0u) << entry.path();
  commit_run(folder, b, synergy::testing::no_sync());  // space freed: the commit goes through
  EXPECT_EQ(committed_run_ids(folder).size(), 2u);
  // The free-space check refuses before writing when the filesystem cannot hold the file.
  const std::string f = error_of([&] { check_free_space(folder, std::size_t{1} << 62); });
  EXPECT_EQ(f.rfind(folder + ": disk full: ", 0), 0u) << f;
  EXPECT_NE(f.find("(free some space and resume)"), std::string::npos) << f;
}

TEST(Integrity, AMergeThatRunsOutOfSpaceKeepsTheOldArchive) {
  TempDir dir("enospc-merge");
  const std::string archive = dir.file("a.h5");
  commit_provenance(runs_folder(archive), current_provenance(), synergy::testing::no_sync());
  commit_run(runs_folder(archive), synergy::testing::real_run("SA.JT.anneal.m0.s1", 0, 40, 2), synergy::testing::no_sync());
  merge_archive(archive, {}, synergy::testing::no_sync());
  const std::vector<char> before = bytes_of(archive);
  commit_run(runs_folder(archive), synergy::testing::real_run("SB.JT.anneal.m0.s1", 0, 40, 2), synergy::testing::no_sync());
  set_archive_write_failure("merge", 1, ENOSPC);
  EXPECT_THROW(merge_archive(archive, {}, synergy::testing::no_sync()), io::WriteError);
  set_archive_write_failure("merge", 0, 0);
  EXPECT_EQ(bytes_of(archive), before);
  for (const auto& entry : fs::directory_iterator(dir.path()))
    EXPECT_NE(entry.path().filename().string().rfind(".tmp~", 0), 0u) << entry.path();
  EXPECT_EQ(merge_archive(archive, {}, synergy::testing::no_sync()).runs, 2);
}

}  // namespace
}  // namespace synergy::archive
