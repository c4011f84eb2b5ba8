// A program of its own on an installed synergy (find_package(synergy)): it registers a synergy model
// and a searcher that the library does not have (downstream_models.cpp; plugin.cpp makes the same
// two a plug-in of the stock `synergy` tool), names them in a study next to the built-in SA and
// "anneal", runs the sweep into an archive, reads the archive back, replays every run and prints
// one line per run. Exit code 0 when every run is stored, within budget and replays bit for bit.
//
//   downstream_sweep DATA.csv OUT.h5     e.g. datasets/synthetic_reaching/reaching.csv /tmp/d.h5
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <exception>
#include <filesystem>
#include <string>
#include <vector>

#include <synergy/archive/archive.hpp>
#include <synergy/study/config.hpp>
#include <synergy/study/replay.hpp>
#include <synergy/study/sources.hpp>
#include <synergy/study/sweep.hpp>

#include "downstream_models.hpp"

namespace {

namespace fs = std::filesystem;

/// A TOML basic string.
std::string toml_string(const std::string& s) {
  std::string q = "\"";
  for (const char c : s) q += (c == '"' || c == '\\') ? std::string{'\\', c} : std::string(1, c);
  return q + "\"";
}

int run(const fs::path& data, const fs::path& output) {
  downstream::register_all();

  // Two reaches of one subject, two models (ours, raw IK) x two searchers (ours, the paper's).
  constexpr std::int64_t budget = 240;
  const std::string text = "[study]\nname = \"downstream\"\nseed = 7\n"
                           "[[sources]]\nformat = \"synthetic\"\npath = " +
                           toml_string(data.filename().string()) +
                           "\nsubjects = [\"P01\"]\ntargets = [1, 12]\n"
                           "[fit]\nbudget = " + std::to_string(budget) + "\n"
                           "[sweep]\nmodels = [\"DownstreamRamp\", \"SA\"]\nsearchers = [\"random_local\", \"anneal\"]\n"
                           "[searcher.random_local]\nper_generation = 8\ninitial_step = 0.25\n";
  synergy::study::StudyConfig study =
      synergy::study::parse_study(text, "downstream.toml", fs::absolute(data).parent_path().string());
  study.output = fs::absolute(output).string();
  const std::vector<synergy::study::TrainingGroup> groups = synergy::study::resolve_training_groups(study);
  const synergy::study::SweepResult result = synergy::study::run_sweep(study, groups, {});

  const synergy::archive::ArchiveReader reader(study.output);
  const std::vector<std::string> ids = reader.run_ids();
  int problems = 0;
  std::printf("%-56s %-14s %-12s %6s %8s %-9s %s\n", "run_id", "model", "searcher", "evals", "dist_cm", "stop",
              "replay");
  for (const std::string& id : ids) {
    const synergy::archive::RunRecord r = reader.run(id);
    const bool ok = r.status == synergy::archive::RunStatus::Ok && std::isfinite(r.best_distance) &&
                    r.evaluations > 0 && r.evaluations <= budget;
    const bool replayed = ok && synergy::study::replay_run(r).bit_identical;
    std::printf("%-56s %-14s %-12s %6lld %8.3f %-9s %s%s\n", id.c_str(), r.model.c_str(), r.cell.searcher.c_str(),
                static_cast<long long>(r.evaluations), r.best_distance * 100.0, r.stop_reason.c_str(),
                !ok ? "-" : replayed ? "identical" : "DIFFERS", ok ? "" : ("  FAILED: " + r.message).c_str());
    if (!ok || !replayed) ++problems;
  }
  const std::size_t expected = 2 * 2 * 2;  // motions x models x searchers
  if (ids.size() != expected) {
    std::fprintf(stderr, "downstream: %zu runs in %s, expected %zu\n", ids.size(), study.output.c_str(), expected);
    ++problems;
  }
  std::printf("downstream: %zu runs, %d problems, %.1f s, archive %s\n", ids.size(), problems,
              result.progress.seconds, study.output.c_str());
  return problems == 0 ? 0 : 1;
}

}  // namespace

int main(int argc, char** argv) {
  if (argc != 3) {
    std::fprintf(stderr, "usage: %s DATA.csv OUT.h5   (DATA.csv: synergy's synthetic reaching set)\n", argv[0]);
    return 2;
  }
  try {
    return run(argv[1], argv[2]);
  } catch (const std::exception& e) {
    std::fprintf(stderr, "downstream: %s\n", e.what());
    return 1;
  }
}
