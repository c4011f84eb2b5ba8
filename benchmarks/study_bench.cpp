// The study runner: the same small sweep with and without the HDF5 archive, so the archive's
// overhead is a ratio measured in one run (BM_Sweep/archive vs BM_Sweep/no_archive).
#include <benchmark/benchmark.h>

#include <filesystem>
#include <fstream>

#include <synergy/archive/archive.hpp>
#include <synergy/archive/integrity.hpp>
#include <synergy/study/sweep.hpp>
#include <synergy/prep/synthetic_reaching.hpp>

namespace synergy {
namespace {

namespace fs = std::filesystem;

/// Twelve fits (4 reaches × SA, SB, SC) on a synthetic subject, evaluated in batches (a study's
/// default); the budget per fit is the benchmark's argument (1200: short runs, the archive's worst
/// case; 4000: the bundled example's).
struct SweepData {
  fs::path dir;
  study::StudyConfig study;
  std::vector<study::TrainingGroup> groups;
  SweepData() {
    dir = fs::temp_directory_path() / ("synergy_bench_sweep_" + std::to_string(::getpid()));
    fs::create_directories(dir);
    prep::SyntheticReachingOptions o;
    o.subjects = 1;
    {
      std::ofstream out(dir / "reaching.csv");
      prep::write_synthetic_reaching_csv(out, prep::generate_synthetic_reaching(o), o);
    }
    const fs::path file = dir / "study.toml";
    std::ofstream(file) << "[study]\nname = \"bench\"\n[[sources]]\nformat = \"synthetic\"\npath = \"reaching.csv\"\n"
                           "targets = [1, 4, 9, 12]\n[fit]\nbudget = 1200\npopulation = 16\n"
                           "[sweep]\nmodels = [\"SA\", \"SB\", \"SC\"]\n";
    study = study::read_study(file.string());
    groups = study::resolve_training_groups(study);
  }
  ~SweepData() { fs::remove_all(dir); }
};

SweepData& data() {
  static SweepData d;
  return d;
}

void BM_Sweep(benchmark::State& state, bool archive) {
  SweepData& d = data();
  d.study.budget = state.range(0);
  int i = 0;
  std::uintmax_t bytes = 0;
  int runs = 0;
  for (auto _ : state) {
    study::StudyConfig s = d.study;
    s.output = (d.dir / ("bench_" + std::to_string(i++) + ".h5")).string();
    study::SweepOptions opt;
    opt.threads = 1;
    opt.write_archive = archive;
    const study::SweepResult r = study::run_sweep(s, d.groups, opt);
    runs = r.progress.done;
    if (archive) {
      bytes = fs::file_size(s.output);
      fs::remove(s.output);
      fs::remove_all(archive::runs_folder(s.output));
    }
  }
  state.counters["runs"] = runs;
  if (archive) state.counters["archive_bytes_per_run"] = static_cast<double>(bytes) / runs;
}
// Interleaved so both variants of one budget run back to back.
BENCHMARK_CAPTURE(BM_Sweep, no_archive, false)->Arg(1200)->Unit(benchmark::kMillisecond)->UseRealTime()->Iterations(3);
BENCHMARK_CAPTURE(BM_Sweep, archive, true)->Arg(1200)->Unit(benchmark::kMillisecond)->UseRealTime()->Iterations(3);
BENCHMARK_CAPTURE(BM_Sweep, no_archive, false)->Arg(4000)->Unit(benchmark::kMillisecond)->UseRealTime()->Iterations(3);
BENCHMARK_CAPTURE(BM_Sweep, archive, true)->Arg(4000)->Unit(benchmark::kMillisecond)->UseRealTime()->Iterations(3);

/// One run of the sweep above (budget 4000, the bundled example's), read back from its archive.
const archive::RunRecord& bench_run() {
  static const archive::RunRecord run = [] {
    SweepData& d = data();
    study::StudyConfig s = d.study;
    s.budget = 4000;
    s.output = (d.dir / "one_run.h5").string();
    study::SweepOptions opt;
    opt.threads = 1;
    (void)study::run_sweep(s, d.groups, opt);
    const archive::ArchiveReader reader(s.output);
    return reader.run(reader.run_ids().front());
  }();
  return run;
}

/// Committing one run file, without fsync (its cost is the disk's): format 3 (built in memory,
/// CRC-32C sealed, written with checked writes, renamed) against the way formats 1 and 2 were
/// written (libhdf5 writing the file on disk, then closed), the same run, one run of the benchmark;
/// and format 3 with the run's study fingerprint (two attributes and a line of the record).
void BM_CommitRun(benchmark::State& state, bool sealed, bool fingerprinted) {
  archive::RunRecord run = bench_run();
  if (fingerprinted) run.fingerprint = {std::string(64, 'a'), std::string(64, 'b')};
  const fs::path folder =
      data().dir / (sealed ? (fingerprinted ? "commit_fingerprinted" : "commit_sealed") : "commit_on_disk");
  fs::create_directories(folder);
  archive::CommitOptions o;
  o.sync = false;
  for (auto _ : state) {
    if (sealed) {
      archive::commit_run(folder.string(), run, o);
    } else {
      archive::h5::File f = archive::h5::File::create((folder / "run.h5").string(), true);
      archive::write_run(f.create_group("runs"), run, o.datasets);
      f.close();
    }
  }
  state.counters["file_bytes"] = static_cast<double>(
      fs::file_size(sealed ? archive::run_file(folder.string(), run.run_id) : (folder / "run.h5").string()));
}
BENCHMARK_CAPTURE(BM_CommitRun, format3_sealed, true, false)->Unit(benchmark::kMillisecond);
BENCHMARK_CAPTURE(BM_CommitRun, format3_fingerprinted, true, true)->Unit(benchmark::kMillisecond);
BENCHMARK_CAPTURE(BM_CommitRun, on_disk_unsealed, false, false)->Unit(benchmark::kMillisecond);

/// What a resume reads of each committed run file to check it: the fingerprint in its record.
void BM_RecordedFingerprint(benchmark::State& state) {
  archive::RunRecord run = bench_run();
  run.fingerprint = {std::string(64, 'a'), std::string(64, 'b')};
  const fs::path folder = data().dir / "recorded_fingerprint";
  archive::CommitOptions o;
  o.sync = false;
  archive::commit_run(folder.string(), run, o);
  const std::string path = archive::run_file(folder.string(), run.run_id);
  for (auto _ : state) benchmark::DoNotOptimize(archive::recorded_fingerprint(path));
}
BENCHMARK(BM_RecordedFingerprint)->Unit(benchmark::kMicrosecond);

/// The integrity check alone: CRC-32C of a committed run file's bytes.
void BM_Crc32cRunFile(benchmark::State& state) {
  const archive::RunRecord& run = bench_run();
  const fs::path folder = data().dir / "crc";
  archive::CommitOptions o;
  o.sync = false;
  archive::commit_run(folder.string(), run, o);
  const std::vector<char> bytes = archive::read_file_bytes(archive::run_file(folder.string(), run.run_id));
  for (auto _ : state) benchmark::DoNotOptimize(archive::crc32c(bytes.data(), bytes.size()));
  state.SetBytesProcessed(static_cast<std::int64_t>(state.iterations() * bytes.size()));
  state.counters["file_bytes"] = static_cast<double>(bytes.size());
}
BENCHMARK(BM_Crc32cRunFile)->Unit(benchmark::kMicrosecond);

/// Reading one run back: a verified (format 3) file, and the same run in a file without an
/// integrity record, which is parsed in a forked child first (the cost of reading format 1 and 2).
void BM_ReadRun(benchmark::State& state, bool verified) {
  const archive::RunRecord& run = bench_run();
  const fs::path folder = data().dir / (verified ? "read_verified" : "read_unverified");
  archive::CommitOptions o;
  o.sync = false;
  std::string path = archive::run_file(folder.string(), run.run_id);
  if (verified) {
    archive::commit_run(folder.string(), run, o);
  } else {
    fs::create_directories(folder);
    archive::h5::File f = archive::h5::File::create(path, true);
    f.set_attr("format", "synergy-run");
    f.set_attr("format_version", 2);
    archive::write_run(f.create_group("runs"), run, o.datasets);
    f.close();
  }
  for (auto _ : state) {
    const archive::h5::File f = archive::h5::File::open_read(path);
    benchmark::DoNotOptimize(archive::read_run(f.open_group("runs"), run.run_id).best_distance);
  }
}
BENCHMARK_CAPTURE(BM_ReadRun, verified, true)->Unit(benchmark::kMillisecond)->UseRealTime();
BENCHMARK_CAPTURE(BM_ReadRun, unverified_probed, false)->Unit(benchmark::kMillisecond)->UseRealTime();

}  // namespace
}  // namespace synergy
