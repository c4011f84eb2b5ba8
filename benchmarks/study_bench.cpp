// The study runner: the same small sweep with and without the HDF5 archive, so the archive's
// overhead is a ratio measured in one run (BM_Sweep/archive vs BM_Sweep/no_archive).
#include <benchmark/benchmark.h>

#include <filesystem>
#include <fstream>

#include <synergy/study/sweep.hpp>
#include <synergy/prep/synthetic_reaching.hpp>

namespace synergy {
namespace {

namespace fs = std::filesystem;

/// Twelve fits (4 reaches × SA, SB, SC) on a synthetic subject; the budget per fit is the
/// benchmark's argument (1200: short runs, the archive's worst case; 4000: the bundled example's).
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
      fs::remove_all(io::runs_folder(s.output));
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

}  // namespace
}  // namespace synergy
