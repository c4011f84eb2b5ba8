// Parse speed of the motion-capture readers on the shared real files (bytes/s = MB/s figures).
// Skipped with a message when ../shared/mocap is absent.
#include <filesystem>
#include <string>
#include <vector>

#include <benchmark/benchmark.h>

#include <synergy/io/asf_amc.hpp>
#include <synergy/io/bvh.hpp>
#include <synergy/io/data_root.hpp>
#include <synergy/io/text_file.hpp>

namespace {

namespace fs = std::filesystem;

fs::path mocap() {  // io/data_root.hpp's order: SYNERGY_DATA, SYNERGY_MOCAP_DIR, else ../shared/mocap
  const synergy::io::DataRoot root = synergy::io::data_root_override();
  return root.path.empty() ? fs::path(SYNERGY_MOCAP_DIR) : fs::path(root.path);
}

struct Text {
  std::string name, text;
};

std::vector<Text> load_all(const fs::path& dir, const std::string& ext) {
  std::vector<Text> out;
  std::error_code ec;
  if (!fs::is_directory(dir, ec)) return out;
  for (const auto& e : fs::directory_iterator(dir, ec))
    if (e.path().extension() == ext) out.push_back({e.path().string(), synergy::io::read_text_file(e.path().string())});
  return out;
}

// All three shared BVH files, parsed from memory (unit detection and unwrapping included).
void BM_ParseBvh(benchmark::State& state) {
  static const std::vector<Text> files = load_all(mocap() / "bvh", ".bvh");
  if (files.empty()) {
    state.SkipWithError("shared BVH files not found (set SYNERGY_DATA)");
    return;
  }
  std::size_t bytes = 0;
  for (auto _ : state)
    for (const Text& f : files) {
      synergy::io::Capture c = synergy::io::parse_bvh(f.text, f.name);
      benchmark::DoNotOptimize(c.motion.values.data());
      bytes += f.text.size();
    }
  state.SetBytesProcessed(static_cast<std::int64_t>(bytes));
}
BENCHMARK(BM_ParseBvh)->Unit(benchmark::kMillisecond);

// All 22 HDM05 AMC clips against their already parsed ASF.
void BM_ParseAmc(benchmark::State& state) {
  const fs::path dir = mocap() / "hdm05_grabHighR";
  static const std::vector<Text> files = load_all(dir / "amc", ".amc");
  if (files.empty()) {
    state.SkipWithError("shared HDM05 AMC files not found (set SYNERGY_DATA)");
    return;
  }
  std::vector<synergy::io::AsfSkeleton> asf;
  for (const Text& f : files) {
    const std::string stem = fs::path(f.name).filename().string();  // HDM_<actor>_...
    asf.push_back(synergy::io::read_asf((dir / "asf" / (stem.substr(0, 6) + ".asf")).string()));
  }
  std::size_t bytes = 0;
  for (auto _ : state)
    for (std::size_t i = 0; i < files.size(); ++i) {
      synergy::io::Capture c = synergy::io::parse_amc(files[i].text, files[i].name, asf[i]);
      benchmark::DoNotOptimize(c.motion.values.data());
      bytes += files[i].text.size();
    }
  state.SetBytesProcessed(static_cast<std::int64_t>(bytes));
}
BENCHMARK(BM_ParseAmc)->Unit(benchmark::kMillisecond);

}  // namespace
