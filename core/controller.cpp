#include <synergy/core/controller.hpp>

#include <synergy/core/errors.hpp>

#include <array>
#include <cmath>
#include <cstdio>
#include <limits>
#include <stdexcept>

#include <synergy/core/validation.hpp>

namespace synergy {
namespace {

/// Collects frames into a Motion (free mode and full synthesis; allocates, not for scoring).
class MotionSink final : public FrameSink {
 public:
  MotionSink(const Chain& chain, int reserve) : chain_(chain) {
    data_.reserve(static_cast<size_t>(reserve) * static_cast<size_t>(chain.num_points()) * 3);
    angles_.reserve(static_cast<size_t>(reserve) * static_cast<size_t>(chain.num_dofs()));
  }
  void frame(int, const VectorQ& theta, const KinematicsWorkspace& ws) override {
    for (int p = 0; p < chain_.num_points(); ++p)
      for (int c = 0; c < 3; ++c) data_.push_back(ws.point(p)[c]);
    for (int k = 0; k < theta.size(); ++k) angles_.push_back(theta[k]);
  }
  Motion take(double rate_hz) {
    Motion m;
    m.name = "synthesized";
    m.rate_hz = rate_hz;
    std::vector<Role> roles;
    for (int p = 0; p < chain_.num_points(); ++p) roles.push_back(chain_.point_role(p));
    const int frames = static_cast<int>(angles_.size() / static_cast<size_t>(chain_.num_dofs()));
    m.resize(frames, roles);
    m.positions = Eigen::Map<const Eigen::Matrix3Xd>(data_.data(), 3, static_cast<Eigen::Index>(data_.size() / 3));
    m.angles = Eigen::Map<const Eigen::MatrixXd>(angles_.data(), chain_.num_dofs(), frames);
    for (int k = 0; k < chain_.num_dofs(); ++k) m.dof_names.push_back(chain_.dof_label(k));
    return m;
  }

 private:
  const Chain& chain_;
  std::vector<double> data_;
  std::vector<double> angles_;
};

/// Streams the paper's distance against a captured motion, frame by frame, without allocating.
class ScoreSink final : public FrameSink {
 public:
  ScoreSink(const Chain& chain, const Motion& captured) : captured_(captured) {
    for (int p = 0; p < chain.num_points(); ++p) {
      const int c = captured.role_index(chain.point_role(p));
      if (c >= 0) pairs_[static_cast<size_t>(count_++)] = {p, c};
    }
    if (count_ == 0) throw InputError("captured motion '" + captured.name + "' shares no point role with the chain");
  }
  void frame(int k, const VectorQ&, const KinematicsWorkspace& ws) override {
    double sum = 0.0;
    for (int i = 0; i < count_; ++i) {
      const auto [p, c] = pairs_[static_cast<size_t>(i)];
      sum += (ws.point(p) - captured_.point(k, c)).norm();
    }
    total_ += sum / count_;
    ++frames_;
  }
  double mean() const { return frames_ > 0 ? total_ / frames_ : std::numeric_limits<double>::infinity(); }

 private:
  const Motion& captured_;
  std::array<std::pair<int, int>, kRoleCount> pairs_{};
  int count_ = 0;
  double total_ = 0.0;
  int frames_ = 0;
};

}  // namespace

std::string_view stop_reason_name(StopReason reason) {
  switch (reason) {
    case StopReason::Reached: return "reached";
    case StopReason::Stalled: return "stalled";
    case StopReason::FrameLimit: return "frame_limit";
    case StopReason::FramesComplete: return "frames_complete";
    case StopReason::NumericalFailure: return "numerical_failure";
  }
  return "unknown";
}

std::string ControllerOptions::validate() const { return check_option_ranges(*this); }

void check_synthesis_inputs(const Chain& chain, const VectorQ& theta0, const Task& task,
                            const ControllerOptions& options) {
  const int n = chain.num_dofs();
  if (theta0.size() != n)
    throw InputError("initial posture has " + std::to_string(theta0.size()) + " angles, chain '" + chain.name() +
                     "' has " + std::to_string(n) + " DoFs");
  if (!theta0.allFinite()) throw InputError("initial posture is not finite");
  if (const std::string e = task.validate(); !e.empty()) throw InputError(e);
  if (const std::string e = options.validate(); !e.empty()) throw InputError("controller options: " + e);
}

void check_scoring_target(const Motion& captured, const ControllerOptions& options) {
  if (captured.frames() < 1) throw InputError("captured motion '" + captured.name + "' has no frames");
  if (options.rate_hz != captured.rate_hz)
    throw InputError("scoring at " + exact_number(options.rate_hz) + " Hz against '" + captured.name +
                     "', captured at " + exact_number(captured.rate_hz) +
                     " Hz: a scoring synthesis runs at its captured motion's rate (scoring_options)");
}

Controller::Controller(const Chain& chain) : chain_(&chain), ws_(chain) {}

SynthesisSummary Controller::run(const VectorQ& theta0, const Task& task, IkOptimiser& optimiser,
                                 const SynergyModel& model, const Params& params,
                                 const ControllerOptions& options, int frames, FrameSink& sink) {
  const Chain& chain = *chain_;
  const int n = chain.num_dofs();
  check_synthesis_inputs(chain, theta0, task, options);
  check_parameters(model, n, params);

  const bool scoring = frames > 0;
  const int total = scoring ? frames : options.max_frames + 1;
  const double dt = 1.0 / options.rate_hz;
  // A tabulating model computes M and φ for this synthesis once (SynergyModel::bind).
  const std::unique_ptr<const SynergyModel> bound = model.bind(params, n, dt, total);
  const SynergyModel& applied = bound ? *bound : model;
  const int last_target = static_cast<int>(task.targets.size()) - 1;
  const int warmup = static_cast<int>(std::ceil(options.rate_hz));

  SynthesisSummary summary;
  summary.stop = scoring ? StopReason::FramesComplete : StopReason::FrameLimit;
  VectorQ theta = theta0;
  if (options.clamp_limits) chain.clamp(theta);
  VectorQ v(n);
  int active = 0, begin = 0, slow = 0;
  bool held = false;
  Eigen::Vector3d previous_ee = Eigen::Vector3d::Zero();
  summary.sub_movements_begun = 1;

  int k = 0;
  for (; k < total; ++k) {
    forward_kinematics_and_jacobian(chain, ws_, theta);
    Eigen::Vector3d dx = task.targets[static_cast<size_t>(active)].target - ws_.end_effector;
    double err = dx.norm();
    if (active < last_target) {
      const int next = task.targets[static_cast<size_t>(active) + 1].begin_frame;
      if ((next >= 0 && k >= next) || (next < 0 && err <= options.reach_tolerance)) {
        ++active;
        begin = k;
        slow = 0;
        ++summary.sub_movements_begun;
        dx = task.targets[static_cast<size_t>(active)].target - ws_.end_effector;
        err = dx.norm();
      }
    }
    sink.frame(k, theta, ws_);
    summary.final_error = err;
    if (k == total - 1) break;
    if (active == last_target && err <= options.reach_tolerance) {
      if (!scoring) {
        summary.stop = StopReason::Reached;
        break;
      }
      if (options.hold_on_reach && !held) {
        held = true;
        summary.held_from_frame = k + 1;
      }
    }
    if (!scoring && k > 0) {
      const double speed = (ws_.end_effector - previous_ee).norm() * options.rate_hz;
      slow = (k - begin >= warmup && speed < options.stall_speed) ? slow + 1 : 0;
      if (slow >= options.stall_frames) {
        summary.stop = StopReason::Stalled;
        break;
      }
    }
    previous_ee = ws_.end_effector;
    if (held) continue;
    const double t = (k - begin) * dt;
    if (!optimiser.velocities(ws_.jacobian, dx, v)) {
      summary.stop = StopReason::NumericalFailure;
      summary.message = "optimiser " + optimiser.name() + " gave a non-finite velocity at frame " + std::to_string(k);
      break;
    }
    applied.apply(t, theta, v, params, v);
    theta.noalias() += dt * v;
    if (!theta.allFinite()) {
      summary.stop = StopReason::NumericalFailure;
      summary.message = "model " + model.name() + " gave a non-finite update at frame " + std::to_string(k);
      break;
    }
    if (options.clamp_limits) chain.clamp(theta);
  }
  summary.frames = std::min(k + 1, total);
  return summary;
}

Motion synthesize(const Chain& chain, const VectorQ& theta0, const Task& task, IkOptimiser& optimiser,
                  const SynergyModel& model, const Params& params, const ControllerOptions& options,
                  SynthesisSummary* summary) {
  Controller controller(chain);
  MotionSink sink(chain, 256);
  const SynthesisSummary s = controller.run(theta0, task, optimiser, model, params, options, 0, sink);
  if (summary) *summary = s;
  return sink.take(options.rate_hz);
}

Motion synthesize_frames(const Chain& chain, const VectorQ& theta0, const Task& task, IkOptimiser& optimiser,
                         const SynergyModel& model, const Params& params, const ControllerOptions& options,
                         int frames, SynthesisSummary* summary) {
  if (frames < 1 || frames > kMaxScoringFrames)
    throw InputError("synthesize_frames: frames must be in [1, " + std::to_string(kMaxScoringFrames) + "], got " +
                     std::to_string(frames));
  Controller controller(chain);
  MotionSink sink(chain, frames);
  const SynthesisSummary s = controller.run(theta0, task, optimiser, model, params, options, frames, sink);
  if (summary) *summary = s;
  return sink.take(options.rate_hz);
}

ControllerOptions scoring_options(const ControllerOptions& options, const Motion& captured) {
  ControllerOptions o = options;
  o.rate_hz = captured.rate_hz;
  return o;
}

double score_against(Controller& controller, const Motion& captured, const VectorQ& theta0, const Task& task,
                     IkOptimiser& optimiser, const SynergyModel& model, const Params& params,
                     const ControllerOptions& options, SynthesisSummary* summary) {
  check_scoring_target(captured, options);
  ScoreSink sink(controller.chain(), captured);
  const SynthesisSummary s =
      controller.run(theta0, task, optimiser, model, params, options, captured.frames(), sink);
  if (summary) *summary = s;
  if (s.stop == StopReason::NumericalFailure) return std::numeric_limits<double>::infinity();
  return sink.mean();
}

}  // namespace synergy
