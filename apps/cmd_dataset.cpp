// synergy dataset: the project's own SYNTHETIC reaching set (prep/synthetic_reaching.hpp).
//   synergy dataset generate [--out datasets/synthetic_reaching/reaching.csv] [--seed N] …
//   synergy dataset info FILE      trials, subjects, frames and tasks of a synthetic set
#include <iostream>
#include <map>
#include <sstream>

#include "apps/cli_common.hpp"
#include "apps/json_output.hpp"
#include <synergy/io/synthetic_csv.hpp>
#include <synergy/prep/synthetic_reaching.hpp>
#include <synergy/io/text_file.hpp>

namespace synergy::cli {
namespace {

struct GenerateArgs {
  prep::SyntheticReachingOptions options;
  std::string out = "datasets/synthetic_reaching/reaching.csv";
  bool force = false;
};

void generate(const GenerateArgs& a) {
  if (const std::string e = a.options.validate(); !e.empty()) throw UsageError("dataset generate: " + e);
  remove_temporaries_on_signal();
  io::OutputGuard guard("dataset generate", a.force);
  if (a.out != "-") guard.output("--out", a.out);
  const auto trials = prep::generate_synthetic_reaching(a.options);
  std::ostringstream out;
  prep::write_synthetic_reaching_csv(out, trials, a.options);
  if (a.out == "-") {
    std::cout << out.str();
    return;
  }
  io::write_text_file_atomic(a.out, out.str(), guard.existing());
  long frames = 0;
  for (const auto& t : trials) frames += t.motion.frames();
  std::cerr << "wrote " << a.out << ": " << trials.size() << " SYNTHETIC trials, " << frames << " frames, "
            << out.str().size() << " bytes\n";
}

void info(const std::string& path, bool json) {
  const auto trials = io::read_synthetic_reaching_csv(path);
  std::map<std::string, int> subjects;
  long frames = 0;
  for (const auto& t : trials) {
    ++subjects[t.motion.tags.at("subject")];
    frames += t.motion.frames();
  }
  if (json) {
    print_json(std::cout, {{"file", path},
                           {"dataset", "synthetic"},
                           {"trials", trials.size()},
                           {"subjects", subjects.size()},
                           {"frames", frames},
                           {"rate_hz", trials.front().motion.rate_hz}});
    return;
  }
  std::cout << path << ": SYNTHETIC reaching set, " << trials.size() << " trials, " << subjects.size()
            << " subjects, " << frames << " frames at " << trials.front().motion.rate_hz << " Hz\n";
  for (const auto& t : trials) {
    const Eigen::Vector3d g = t.task.targets[0].target;
    std::cout << "  " << t.motion.name << ": " << t.motion.frames() << " frames, target (" << g.x() << ", " << g.y()
              << ", " << g.z() << ") m, return from frame " << t.task.targets[1].begin_frame << "\n";
  }
}

}  // namespace

void add_dataset_command(CLI::App& app) {
  CLI::App* cmd = app.add_subcommand("dataset", "The bundled SYNTHETIC reaching set: generate it or describe one");
  cmd->require_subcommand(1);
  auto g = std::make_shared<GenerateArgs>();
  CLI::App* gen = cmd->add_subcommand("generate", "Generate the SYNTHETIC reaching set (deterministic for a seed)");
  gen->add_option("--out", g->out, "Output CSV ('-' for standard output)")->capture_default_str();
  gen->add_option("--seed", g->options.seed, "Seed of every random draw")->capture_default_str();
  gen->add_option("--subjects", g->options.subjects, "Number of synthetic subjects")->capture_default_str();
  gen->add_option("--repetitions", g->options.repetitions, "Trials per target and subject")->capture_default_str();
  gen->add_option("--rate", g->options.rate_hz, "Frame rate in Hz")->capture_default_str();
  gen->add_option("--duration", g->options.reach_duration, "Mean reach (and return) duration in s")
      ->capture_default_str();
  gen->add_option("--noise", g->options.noise, "Marker noise, standard deviation per coordinate (m)")
      ->capture_default_str();
  add_force_flag(*gen, g->force);
  gen->callback([g] { generate(*g); });
  auto file = std::make_shared<std::string>();
  auto json = std::make_shared<bool>(false);
  CLI::App* inf = cmd->add_subcommand("info", "Describe a synthetic reaching CSV");
  inf->add_option("file", *file, "CSV written by 'synergy dataset generate'")->required();
  inf->add_flag("--json", *json, "JSON summary");
  inf->callback([file, json] { info(*file, *json); });
}

}  // namespace synergy::cli
