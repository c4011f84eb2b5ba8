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
  /// With `captured_speed`, also the speed error of the hand (ScoreParts).
  ScoreSink(const Chain& chain, const Motion& captured, const Eigen::VectorXd* captured_speed = nullptr,
            double rate_hz = 0.0)
      : captured_(captured), speed_(captured_speed), rate_(rate_hz) {
    for (int p = 0; p < chain.num_points(); ++p) {
      const int c = captured.role_index(chain.point_role(p));
      if (c >= 0) pairs_[static_cast<size_t>(count_++)] = {p, c};
      if (chain.point_role(p) == Role::EndEffector) hand_ = p;
    }
    if (count_ == 0) throw InputError("captured motion '" + captured.name + "' shares no point role with the chain");
    if (speed_ && hand_ < 0) throw InputError("speed error: the chain has no end effector");
  }
  void frame(int k, const VectorQ&, const KinematicsWorkspace& ws) override {
    double sum = 0.0;
    for (int i = 0; i < count_; ++i) {
      const auto [p, c] = pairs_[static_cast<size_t>(i)];
      sum += (ws.point(p) - captured_.point(k, c)).norm();
    }
    total_ += sum / count_;
    ++frames_;
    if (!speed_) return;
    // v(f) = ‖x(f+1) − x(f−1)‖·rate/2, one-sided at the ends (core end_effector_speed): frame k
    // completes v(k − 1).
    const Eigen::Vector3d x = ws.point(hand_);
    if (k == 1) add_speed(0, (x - before_).norm() * rate_ / 1);
    else if (k >= 2) add_speed(k - 1, (x - before_).norm() * rate_ / 2);
    before_ = last_;
    last_ = x;
    if (k == 0) before_ = x;
  }
  double mean() const { return frames_ > 0 ? total_ / frames_ : std::numeric_limits<double>::infinity(); }
  /// The speed error once every frame is in: the last frame's one-sided speed, then the mean.
  double speed_mean() {
    if (frames_ < 1) return std::numeric_limits<double>::infinity();
    add_speed(frames_ - 1, frames_ == 1 ? 0.0 : (last_ - before_).norm() * rate_ / 1);
    return speed_total_ / frames_;
  }

 private:
  void add_speed(int f, double v) {
    if (f < speed_->size()) speed_total_ += std::abs(v - (*speed_)[f]);
  }
  const Motion& captured_;
  const Eigen::VectorXd* speed_;
  double rate_;
  std::array<std::pair<int, int>, kRoleCount> pairs_{};
  int count_ = 0;
  int hand_ = -1;
  double total_ = 0.0;
  int frames_ = 0;
  Eigen::Vector3d before_ = Eigen::Vector3d::Zero(), last_ = Eigen::Vector3d::Zero();
  double speed_total_ = 0.0;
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
  // A model that shapes the target (MinJerkTarget) is steered from the hand's position when each
  // sub-movement began.
  const bool shaped = model.shapes_target();
  Eigen::Vector3d start_ee = Eigen::Vector3d::Zero();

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
        start_ee = ws_.end_effector;
      }
    }
    if (k == 0) start_ee = ws_.end_effector;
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
    if (shaped) dx = model.shaped_target(t, start_ee, task.targets[static_cast<size_t>(active)].target, params) - ws_.end_effector;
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

ScoreParts score_parts_against(Controller& controller, const Motion& captured, const Eigen::VectorXd& captured_speed,
                               const VectorQ& theta0, const Task& task, IkOptimiser& optimiser,
                               const SynergyModel& model, const Params& params, const ControllerOptions& options,
                               SynthesisSummary* summary) {
  check_scoring_target(captured, options);
  if (captured_speed.size() != captured.frames())
    throw InputError("speed error: " + std::to_string(captured_speed.size()) + " captured speeds for the " +
                     std::to_string(captured.frames()) + " frames of '" + captured.name + "'");
  ScoreSink sink(controller.chain(), captured, &captured_speed, options.rate_hz);
  const SynthesisSummary s =
      controller.run(theta0, task, optimiser, model, params, options, captured.frames(), sink);
  if (summary) *summary = s;
  if (s.stop == StopReason::NumericalFailure) return {};
  return {sink.mean(), sink.speed_mean()};
}

double speed_error(const Eigen::VectorXd& a, const Eigen::VectorXd& b) {
  const Eigen::Index n = std::min(a.size(), b.size());
  if (n == 0) return std::numeric_limits<double>::infinity();
  double total = 0.0;
  for (Eigen::Index f = 0; f < n; ++f) total += std::abs(a[f] - b[f]);
  return total / static_cast<double>(n);
}

}  // namespace synergy
