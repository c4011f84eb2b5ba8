#include <synergy/core/batch_scorer.hpp>

#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <cstring>
#include <limits>
#include <string>

#include <synergy/core/batch_kernel.hpp>
#include <synergy/core/errors.hpp>

namespace synergy {
namespace {

using batch_detail::Setup;
static_assert(kMaxBatchLanes == batch_detail::kMaxLanes);
static_assert(batch_detail::kMaxDofs == kMaxDofs && batch_detail::kMaxJoints == kMaxJoints &&
              batch_detail::kRoleCount == kRoleCount);

/// The scalar PseudoInverse on one lane of the batch (core/batch_kernel.hpp SvdLane).
bool svd_lane(const double* jacobian, const double* dx, double* v, int n, double gain, double min_singular) {
  Jacobian j(3, n);
  for (int d = 0; d < n; ++d)
    for (int r = 0; r < 3; ++r) j(r, d) = jacobian[3 * d + r];
  VectorQ out(n);
  PseudoInverse optimiser(gain, min_singular);
  const bool ok = optimiser.velocities(j, Eigen::Vector3d(dx[0], dx[1], dx[2]), out);
  for (int d = 0; d < n; ++d) v[d] = out[d];
  return ok;
}

bool cpu_has(SimdIsa isa) {
#if defined(__x86_64__) || defined(__i386__)
  switch (isa) {
    case SimdIsa::Generic: return true;
    case SimdIsa::Avx2: return __builtin_cpu_supports("avx2");
    case SimdIsa::Avx512: return __builtin_cpu_supports("avx512f");
  }
  return false;
#else
  return isa == SimdIsa::Generic;
#endif
}

bool built_for(SimdIsa isa) {
  switch (isa) {
    case SimdIsa::Generic: return true;
#ifdef SYNERGY_BATCH_X86
    case SimdIsa::Avx2:
    case SimdIsa::Avx512: return true;
#else
    case SimdIsa::Avx2:
    case SimdIsa::Avx512: return false;
#endif
  }
  return false;
}

void run_kernel(SimdIsa isa, const Setup& s, const double* lane_params, double* out) {
  switch (isa) {
#ifdef SYNERGY_BATCH_X86
    case SimdIsa::Avx512: batch_detail::run_avx512(s, lane_params, out); return;
    case SimdIsa::Avx2: batch_detail::run_avx2(s, lane_params, out); return;
#endif
    default: batch_detail::run_generic(s, lane_params, out); return;
  }
}

}  // namespace

std::string_view simd_isa_name(SimdIsa isa) {
  switch (isa) {
    case SimdIsa::Generic: return "generic";
    case SimdIsa::Avx2: return "avx2";
    case SimdIsa::Avx512: return "avx512";
  }
  return "unknown";
}

int simd_lanes(SimdIsa isa) { return isa == SimdIsa::Avx512 ? batch_detail::kMaxLanes : isa == SimdIsa::Avx2 ? 4 : 2; }

bool simd_isa_available(SimdIsa isa) { return built_for(isa) && cpu_has(isa); }

SimdIsa default_simd_isa() {
  const char* forced = std::getenv("SYNERGY_SIMD");
  if (forced != nullptr && *forced != '\0') {
    for (const SimdIsa isa : {SimdIsa::Generic, SimdIsa::Avx2, SimdIsa::Avx512})
      if (simd_isa_name(isa) == forced) {
        if (!simd_isa_available(isa))
          throw InputError(std::string("SYNERGY_SIMD: '") + forced + "': this build or CPU cannot run it");
        return isa;
      }
    throw InputError(std::string("SYNERGY_SIMD: '") + forced + "': unknown (generic, avx2 or avx512)");
  }
  for (const SimdIsa isa : {SimdIsa::Avx512, SimdIsa::Avx2})
    if (simd_isa_available(isa)) return isa;
  return SimdIsa::Generic;
}

bool BatchScorer::supports(const IkOptimiser& optimiser, const SynergyModel& model) {
  return optimiser.batch_form().has_value() && dynamic_cast<const ComposedModel*>(&model) != nullptr;
}

BatchScorer::BatchScorer(const Chain& chain, const Motion& captured, const VectorQ& theta0, const Task& task,
                         const IkOptimiser& optimiser, const SynergyModel& model, const ControllerOptions& options,
                         SimdIsa isa)
    : isa_(isa), lanes_(simd_lanes(isa)), setup_(std::make_unique<Setup>()) {
  if (!simd_isa_available(isa))
    throw InputError("batched scoring: instruction set " + std::string(simd_isa_name(isa)) +
                     ": this build or CPU cannot run it");
  const auto form = optimiser.batch_form();
  const auto* composed = dynamic_cast<const ComposedModel*>(&model);
  if (!form || composed == nullptr)
    throw InputError("batched scoring: optimiser " + optimiser.name() + " with model " + model.name() +
                     " has no batched kernel (user optimisers and models keep the scalar path)");
  check_synthesis_inputs(chain, theta0, task, options);
  check_scoring_target(captured, options);
  const int n = chain.num_dofs();
  if (static_cast<int>(task.targets.size()) > batch_detail::kMaxTargets)
    throw InputError("batched scoring: a task of " + std::to_string(task.targets.size()) + " targets (at most " +
                     std::to_string(batch_detail::kMaxTargets) + ")");

  Setup& s = *setup_;
  s.n = n;
  s.joints = chain.num_joints();
  for (int j = 0; j < s.joints; ++j) {
    for (int r = 0; r < 3; ++r) s.offset[j][r] = chain.joint(j).offset[r];
    s.first_dof[j] = chain.first_dof(j);
  }
  s.first_dof[s.joints] = n;
  VectorQ start = theta0;
  if (options.clamp_limits) chain.clamp(start);
  for (int d = 0; d < n; ++d) {
    for (int r = 0; r < 3; ++r) s.axis[d][r] = chain.axis(d)[r];
    s.aligned[d] = chain.aligned_axis(d);
    s.joint_of_dof[d] = chain.joint_of_dof(d);
    s.lower[d] = chain.lower()[d];
    s.upper[d] = chain.upper()[d];
    s.theta0[d] = start[d];
  }
  for (int r = 0; r < 3; ++r) s.end_offset[r] = chain.end_offset()[r];
  for (int p = 0; p < chain.num_points(); ++p) {
    const int c = captured.role_index(chain.point_role(p));
    if (c >= 0) {
      s.pair_point[s.pairs] = p;
      s.pair_captured[s.pairs] = c;
      ++s.pairs;
    }
  }
  if (s.pairs == 0) throw InputError("captured motion '" + captured.name + "' shares no point role with the chain");
  s.captured = captured.positions.data();
  s.captured_points = captured.points();
  s.frames = captured.frames();
  s.targets = static_cast<int>(task.targets.size());
  for (int t = 0; t < s.targets; ++t) {
    for (int r = 0; r < 3; ++r) s.target[t][r] = task.targets[static_cast<size_t>(t)].target[r];
    s.begin_frame[t] = task.targets[static_cast<size_t>(t)].begin_frame;
  }
  s.dt = 1.0 / options.rate_hz;
  s.tolerance = options.reach_tolerance;
  s.clamp = options.clamp_limits;
  s.hold = options.hold_on_reach;
  switch (form->kind) {
    case BatchIkForm::Kind::JT: s.ik = batch_detail::Ik::JT; break;
    case BatchIkForm::Kind::NJT: s.ik = batch_detail::Ik::NJT; break;
    case BatchIkForm::Kind::SVD: s.ik = batch_detail::Ik::SVD; break;
    case BatchIkForm::Kind::DLS: s.ik = batch_detail::Ik::DLS; break;
  }
  s.gain = form->gain;
  s.extra = form->extra;
  s.svd_lane = svd_lane;
  switch (composed->gain_kind()) {
    case GainKind::Shared: s.gain_kind = batch_detail::Gain::Shared; break;
    case GainKind::PerDof: s.gain_kind = batch_detail::Gain::PerDof; break;
    case GainKind::Full: s.gain_kind = batch_detail::Gain::Full; break;
  }
  switch (composed->time_kind()) {
    case TimeKind::Constant: s.time_kind = batch_detail::Time::Constant; break;
    case TimeKind::SharedSigmoid: s.time_kind = batch_detail::Time::SharedSigmoid; break;
    case TimeKind::PerDofSigmoid: s.time_kind = batch_detail::Time::PerDofSigmoid; break;
    case TimeKind::MinJerk: s.time_kind = batch_detail::Time::MinJerk; break;
    case TimeKind::Bell: s.time_kind = batch_detail::Time::Bell; break;
    case TimeKind::PerDofBell: s.time_kind = batch_detail::Time::PerDofBell; break;
  }
  parameter_count_ = model.parameter_count(n);
  lane_params_.assign(static_cast<size_t>(parameter_count_) * static_cast<size_t>(lanes_), 0.0);
}

BatchScorer::~BatchScorer() = default;
BatchScorer::BatchScorer(const BatchScorer& other)
    : isa_(other.isa_),
      lanes_(other.lanes_),
      parameter_count_(other.parameter_count_),
      setup_(std::make_unique<Setup>(*other.setup_)),
      lane_params_(other.lane_params_) {}
BatchScorer& BatchScorer::operator=(const BatchScorer& other) {
  if (this != &other) *this = BatchScorer(other);
  return *this;
}
BatchScorer::BatchScorer(BatchScorer&&) noexcept = default;
BatchScorer& BatchScorer::operator=(BatchScorer&&) noexcept = default;

void BatchScorer::score(const Eigen::Ref<const Eigen::MatrixXd>& params, double* out) {
  if (params.rows() != parameter_count_)
    throw InputError("batched scoring: model takes " + std::to_string(parameter_count_) + " parameters, got " +
                     std::to_string(params.rows()));
  const int count = static_cast<int>(params.cols());
  const size_t K = static_cast<size_t>(lanes_);
  double lane_out[batch_detail::kMaxLanes];
  for (int first = 0; first < count; first += lanes_) {
    // A short last batch repeats its last vector in the spare lanes, whose results are dropped.
    for (size_t l = 0; l < K; ++l) {
      const Eigen::Index column = std::min<Eigen::Index>(first + static_cast<Eigen::Index>(l), count - 1);
      for (int i = 0; i < parameter_count_; ++i) lane_params_[static_cast<size_t>(i) * K + l] = params(i, column);
    }
    run_kernel(isa_, *setup_, lane_params_.data(), lane_out);
    for (int l = 0; l < lanes_ && first + l < count; ++l)
      out[first + l] = params.col(first + l).allFinite() ? lane_out[l] : std::numeric_limits<double>::infinity();
  }
}

}  // namespace synergy
