// synergy synthesize: one motion from a start posture towards one or more targets.
#include <cmath>
#include <iostream>
#include <numbers>

#include "apps/cli_common.hpp"
#include "apps/json_output.hpp"
#include <synergy/core/errors.hpp>
#include <synergy/core/controller.hpp>
#include <synergy/core/synergy_model.hpp>
#include <synergy/io/motion_csv.hpp>

namespace synergy::cli {
namespace {

struct SynthesizeArgs {
  ChainArgs chain;
  IkArgs ik;
  std::string start;
  std::vector<std::string> targets;
  std::string model = "SA";
  std::string params;
  ControllerOptions controller;
  int frames = 0;
  std::string out;
  bool json = false;
  bool force = false;
};

void run(const SynthesizeArgs& a) {
  remove_temporaries_on_signal();
  io::OutputGuard guard("synthesize", a.force);
  guard.input(a.chain.chain_file, "the chain file this command reads");
  if (!a.out.empty()) guard.output("--out", a.out);
  const Chain chain = a.chain.build();
  const int n = chain.num_dofs();
  VectorQ theta0 = VectorQ::Zero(n);
  if (!a.start.empty()) {
    const auto v = parse_list(a.start, "--start-deg");
    if (static_cast<int>(v.size()) != n)
      throw UsageError("--start-deg: chain '" + chain.name() + "' has " + std::to_string(n) + " DoFs, got " +
                       std::to_string(v.size()) + " angles");
    for (int k = 0; k < n; ++k) theta0[k] = v[static_cast<size_t>(k)] * std::numbers::pi / 180.0;
  }
  Task task;
  for (const std::string& t : a.targets) {
    const auto v = parse_list(t, "--target");
    if (v.size() != 3) throw UsageError("--target: expected x,y,z in metres, got '" + t + "'");
    task.targets.push_back({Eigen::Vector3d(v[0], v[1], v[2]), -1});
  }
  auto model = make_synergy_model(a.model);
  Params p = model->neutral(n);
  if (!a.params.empty()) {
    const auto v = parse_list(a.params, "--params");
    if (static_cast<int>(v.size()) != model->parameter_count(n))
      throw UsageError("--params: model " + model->name() + " takes " + std::to_string(model->parameter_count(n)) +
                       " parameters for " + std::to_string(n) + " DoFs, got " + std::to_string(v.size()));
    p = Eigen::Map<const Eigen::VectorXd>(v.data(), static_cast<Eigen::Index>(v.size()));
  }
  auto optimiser = make_ik_optimiser(a.ik.name, a.ik.options);
  if (const std::string e = a.controller.validate(); !e.empty()) throw UsageError(e);
  SynthesisSummary summary;
  const Motion motion = a.frames > 0
                            ? synthesize_frames(chain, theta0, task, *optimiser, *model, p, a.controller, a.frames, &summary)
                            : synthesize(chain, theta0, task, *optimiser, *model, p, a.controller, &summary);
  // A failed synthesis writes nothing (no partial CSV): the message says where it failed.
  if (summary.stop == StopReason::NumericalFailure) throw Failure(summary.message);
  if (!a.out.empty()) io::write_motion_csv(a.out, motion, guard.existing());
  else if (!a.json) io::write_motion_csv(std::cout, motion);
  if (a.json) {
    const Eigen::Vector3d ee = motion.end_effector(motion.frames() - 1);
    print_json(std::cout, {{"chain", chain.name()},
                           {"ik", optimiser->name()},
                           {"model", model->name()},
                           {"parameters", std::vector<double>(p.data(), p.data() + p.size())},
                           {"rate_hz", motion.rate_hz},
                           {"frames", summary.frames},
                           {"duration_s", motion.duration()},
                           {"stop", stop_reason_name(summary.stop)},
                           {"sub_movements_begun", summary.sub_movements_begun},
                           {"final_error_m", summary.final_error},
                           {"final_end_effector_m", std::vector<double>{ee.x(), ee.y(), ee.z()}},
                           {"message", summary.message},
                           {"out", a.out}});
  }
}

}  // namespace

void add_synthesize_command(CLI::App& app) {
  auto args = std::make_shared<SynthesizeArgs>();
  CLI::App* cmd = app.add_subcommand("synthesize", "Synthesise one motion towards targets (CSV of joint positions)");
  args->chain.add(*cmd);
  args->ik.add(*cmd);
  cmd->add_option("--start-deg", args->start, "Initial posture Θ0, one angle per DoF in degrees (default all 0)");
  cmd->add_option("--target", args->targets, "Target x,y,z in metres, trunk frame; repeat for a sequence")
      ->required();
  cmd->add_option("--model", args->model, "Synergy model: SA, SB, SC, SD or GAIN-TIME (e.g. MA-phiB)")
      ->capture_default_str();
  cmd->add_option("--params", args->params, "Model parameters, comma-separated (default: the neutral model)");
  cmd->add_option("--rate", args->controller.rate_hz, "Frame rate f in Hz (dt = 1/f)")->capture_default_str();
  cmd->add_option("--frames", args->frames,
                  "Scoring mode: synthesise exactly this many frames (at most " + std::to_string(kMaxScoringFrames) +
                      "), holding once the last target is reached")
      ->check(CLI::Range(0, kMaxScoringFrames));
  cmd->add_option("--max-frames", args->controller.max_frames, "Free mode: frame limit")->capture_default_str();
  cmd->add_option("--tolerance", args->controller.reach_tolerance, "Reach tolerance in metres")
      ->capture_default_str();
  cmd->add_flag("--no-clamp", [args](std::int64_t) { args->controller.clamp_limits = false; },
                "Do not clamp Θ into the joint limits");
  cmd->add_option("--out", args->out, "Write the motion as CSV here (default: standard output)");
  cmd->add_flag("--json", args->json, "Print a JSON summary on standard output");
  add_force_flag(*cmd, args->force);
  cmd->callback([args] { run(*args); });
}

}  // namespace synergy::cli
