#include <synergy/prep/retarget.hpp>

#include <synergy/core/errors.hpp>

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <stdexcept>
#include <vector>

#include <Eigen/Cholesky>
#include <Eigen/Geometry>

#include <synergy/core/kinematics.hpp>

namespace synergy::prep {
namespace {

double median(std::vector<double> v) {
  if (v.empty()) return std::numeric_limits<double>::quiet_NaN();
  const std::size_t m = v.size() / 2;
  std::nth_element(v.begin(), v.begin() + static_cast<std::ptrdiff_t>(m), v.end());
  double med = v[m];
  if (v.size() % 2 == 0) med = 0.5 * (med + *std::max_element(v.begin(), v.begin() + static_cast<std::ptrdiff_t>(m)));
  return med;
}

double median_distance(const Motion& m, Role a, Role b) {
  const int ia = m.role_index(a), ib = m.role_index(b);
  if (ia < 0 || ib < 0) return std::numeric_limits<double>::quiet_NaN();
  std::vector<double> d(static_cast<std::size_t>(m.frames()));
  for (int f = 0; f < m.frames(); ++f) d[static_cast<std::size_t>(f)] = (m.point(f, ia) - m.point(f, ib)).norm();
  return median(std::move(d));
}

/// A captured point matched to a chain point.
struct Pair {
  int chain_point;
  Role role;
  Eigen::Vector3d target;  // captured point in the chain's frame (− root)
};

double residuals(const Chain& chain, KinematicsWorkspace& ws, const VectorQ& theta, const std::vector<Pair>& pairs,
                 double eps, Eigen::VectorXd& r, Eigen::MatrixXd* jac) {
  forward_kinematics(chain, ws, theta);
  const int n = chain.num_dofs();
  const int rows = 3 * static_cast<int>(pairs.size());
  for (std::size_t i = 0; i < pairs.size(); ++i) {
    const int p = pairs[i].chain_point;
    const Eigen::Vector3d x = ws.point(p);
    r.segment<3>(3 * static_cast<Eigen::Index>(i)) = x - pairs[i].target;
    if (jac)
      for (int k = 0; k < n; ++k) {
        const int j = chain.joint_of_dof(k);
        // A joint's own DoFs turn about its origin: they move only points beyond it.
        const bool moves = p >= chain.num_joints() || j < p;
        jac->block<3, 1>(3 * static_cast<Eigen::Index>(i), k) =
            moves ? Eigen::Vector3d(ws.dof_axis[static_cast<std::size_t>(k)].cross(x - ws.joint_position[static_cast<std::size_t>(j)]))
                  : Eigen::Vector3d::Zero();
      }
  }
  const double s = std::sqrt(eps);
  r.segment(rows, n) = s * theta;
  if (jac) jac->bottomRows(n) = s * Eigen::MatrixXd::Identity(n, n);
  return r.squaredNorm();
}

}  // namespace

SegmentLengths measure_segment_lengths(const Motion& motion) {
  if (motion.frames() < 1 || motion.points() < 1)
    throw InputError("measure_segment_lengths: motion '" + motion.name + "' is empty");
  SegmentLengths l;
  l.frames = motion.frames();
  l.clavicle = median_distance(motion, Role::Clavicle, Role::Shoulder);
  l.upper_arm = median_distance(motion, Role::Shoulder, Role::Elbow);
  l.forearm = median_distance(motion, Role::Elbow, Role::Wrist);
  l.hand = median_distance(motion, Role::Wrist, Role::EndEffector);
  l.elbow_to_end_effector = median_distance(motion, Role::Elbow, Role::EndEffector);
  return l;
}

ArmDimensions arm_dimensions_from(const SegmentLengths& l, const ArmDimensions& defaults) {
  ArmDimensions d = defaults;
  if (std::isfinite(l.clavicle)) d.clavicle = l.clavicle;
  if (std::isfinite(l.upper_arm)) d.upper_arm = l.upper_arm;
  if (std::isfinite(l.forearm)) d.forearm = l.forearm;
  if (std::isfinite(l.hand)) d.hand = l.hand;
  if (!std::isfinite(l.forearm) && !std::isfinite(l.hand) && std::isfinite(l.elbow_to_end_effector)) {
    const double share = defaults.forearm / (defaults.forearm + defaults.hand);
    d.forearm = share * l.elbow_to_end_effector;
    d.hand = l.elbow_to_end_effector - d.forearm;
  }
  return d;
}

std::string RetargetOptions::validate() const {
  if (frame < 0) return "frame: " + std::to_string(frame) + ": must be ≥ 0";
  if (max_iterations < 1) return "max_iterations: " + std::to_string(max_iterations) + ": must be ≥ 1";
  if (!(tolerance >= 0.0)) return "tolerance: must be ≥ 0";
  if (!(initial_damping > 0.0) || !std::isfinite(initial_damping)) return "initial_damping: must be finite and > 0";
  if (!(regularisation >= 0.0) || !std::isfinite(regularisation)) return "regularisation: must be finite and ≥ 0";
  if (starts < 1 || starts > 1000) return "starts: " + std::to_string(starts) + ": must be in [1, 1000]";
  return {};
}

RetargetResult fit_initial_posture(const Chain& chain, const Motion& motion, const ArmDimensions& dimensions,
                                   const RetargetOptions& options) {
  if (const std::string e = options.validate(); !e.empty()) throw InputError("retarget: " + e);
  if (const std::string e = motion.validate(); !e.empty())
    throw InputError("retarget: motion '" + motion.name + "': " + e);
  if (options.frame >= motion.frames())
    throw InputError("retarget: frame " + std::to_string(options.frame) + " outside motion '" +
                                motion.name + "' of " + std::to_string(motion.frames()) + " frames");
  const int f = options.frame;
  const int n = chain.num_dofs();
  if (options.initial && options.initial->size() != n)
    throw InputError("retarget: initial posture has " + std::to_string(options.initial->size()) + " angles, chain '" +
                     chain.name() + "' has " + std::to_string(n) + " DoFs");
  RetargetResult res;
  res.dimensions = dimensions;

  // Root placement and which DoFs are free.
  KinematicsWorkspace ws(chain);
  VectorQ zero = VectorQ::Zero(n);
  forward_kinematics(chain, ws, zero);
  int chain_clavicle = -1, chain_shoulder = -1;
  for (int p = 0; p < chain.num_points(); ++p) {
    if (chain.point_role(p) == Role::Clavicle) chain_clavicle = p;
    if (chain.point_role(p) == Role::Shoulder) chain_shoulder = p;
  }
  const int cap_clavicle = motion.role_index(Role::Clavicle);
  const int cap_shoulder = motion.role_index(Role::Shoulder);
  std::vector<bool> fixed(static_cast<std::size_t>(n), false);
  if (cap_clavicle >= 0 && chain_clavicle >= 0) {
    res.root = motion.point(f, cap_clavicle) - ws.point(chain_clavicle);
  } else {
    if (cap_shoulder < 0 || chain_shoulder < 0)
      throw InputError("retarget: motion '" + motion.name + "' and chain '" + chain.name() +
                                  "' share neither a clavicle nor a shoulder to anchor the root");
    res.root = motion.point(f, cap_shoulder) - ws.point(chain_shoulder);
    // The joints before the shoulder only move the whole arm; with the shoulders made to coincide
    // they stay at zero.
    for (int k = 0; k < n; ++k)
      if (chain.joint_of_dof(k) < chain_shoulder) fixed[static_cast<std::size_t>(k)] = true;
    res.clavicle_fixed = chain_shoulder > 0;
  }

  std::vector<Pair> pairs;
  for (int p = 0; p < chain.num_points(); ++p) {
    const Role role = chain.point_role(p);
    const int c = motion.role_index(role);
    if (c < 0) continue;
    pairs.push_back({p, role, motion.point(f, c) - res.root});
  }
  bool distal = false;
  for (const Pair& pr : pairs) distal |= pr.role == Role::Elbow || pr.role == Role::Wrist || pr.role == Role::EndEffector;
  if (!distal)
    throw InputError("retarget: motion '" + motion.name + "' has no elbow, wrist or end effector to fit");

  const int rows = 3 * static_cast<int>(pairs.size()) + n;
  Eigen::VectorXd r(rows), r_try(rows);
  Eigen::MatrixXd J(rows, n);
  Eigen::MatrixXd A(n, n);
  Eigen::VectorXd g(n);

  double best_cost = std::numeric_limits<double>::infinity();
  VectorQ best = zero;
  std::uint64_t state = 0x9E3779B97F4A7C15ull;
  const auto uniform = [&state]() {
    state = state * 6364136223846793005ull + 1442695040888963407ull;
    return static_cast<double>(state >> 11) * (1.0 / 9007199254740992.0);
  };
  for (int s = 0; s < options.starts; ++s) {
    VectorQ theta = s == 0 && options.initial ? *options.initial : zero;
    if (s > 0)
      for (int k = 0; k < n; ++k) {
        const double u = uniform();
        if (!fixed[static_cast<std::size_t>(k)]) theta[k] = chain.lower()[k] + u * (chain.upper()[k] - chain.lower()[k]);
      }
    chain.clamp(theta);
    for (int k = 0; k < n; ++k)
      if (fixed[static_cast<std::size_t>(k)]) theta[k] = 0.0;
    double lambda = options.initial_damping;
    double cost = residuals(chain, ws, theta, pairs, options.regularisation, r, &J);
    int it = 0;
    bool converged = false;
    while (it < options.max_iterations && !converged) {
      ++it;
      for (int k = 0; k < n; ++k)
        if (fixed[static_cast<std::size_t>(k)]) J.col(k).setZero();
      A.noalias() = J.transpose() * J;
      g.noalias() = J.transpose() * r;
      bool improved = false;
      for (int attempt = 0; attempt < 12 && !improved; ++attempt) {
        Eigen::MatrixXd Ad = A;
        for (int k = 0; k < n; ++k) Ad(k, k) += lambda * (1.0 + A(k, k));
        const Eigen::VectorXd step = Ad.ldlt().solve(-g);
        VectorQ trial = theta + step;
        chain.clamp(trial);
        for (int k = 0; k < n; ++k)
          if (fixed[static_cast<std::size_t>(k)]) trial[k] = 0.0;
        const double c = residuals(chain, ws, trial, pairs, options.regularisation, r_try, nullptr);
        if (std::isfinite(c) && c < cost) {
          const double gain = cost - c;
          theta = trial;
          cost = c;
          lambda = std::max(lambda / 3.0, 1e-12);
          improved = true;
          converged = gain < options.tolerance;
        } else {
          lambda *= 4.0;
        }
      }
      if (!improved) break;
      residuals(chain, ws, theta, pairs, options.regularisation, r, &J);
    }
    if (cost < best_cost) {
      best_cost = cost;
      best = theta;
      res.iterations = it;
    }
  }

  res.theta0 = best;
  forward_kinematics(chain, ws, best);
  double sum = 0.0;
  for (const Pair& pr : pairs) {
    const double e = (ws.point(pr.chain_point) - pr.target).norm();
    res.residual[static_cast<std::size_t>(pr.role)] = e;
    res.max_residual = std::max(res.max_residual, e);
    sum += e * e;
  }
  res.points_fitted = static_cast<int>(pairs.size());
  res.rms_residual = std::sqrt(sum / static_cast<double>(pairs.size()));
  res.message = "fitted " + std::to_string(pairs.size()) + " points" +
                (res.clavicle_fixed ? " (no captured clavicle: shoulders coincide, clavicle DoFs fixed at 0)" : "");
  return res;
}

RetargetResult retarget(const Motion& motion, const ArmDimensions& defaults, const RetargetOptions& options,
                        Chain* chain_out) {
  const ArmDimensions dims = arm_dimensions_from(measure_segment_lengths(motion), defaults);
  if (const std::string e = dims.validate(); !e.empty())
    throw InputError("retarget: motion '" + motion.name + "': measured arm: " + e);
  Chain chain = default_arm_chain(dims);
  RetargetResult res = fit_initial_posture(chain, motion, dims, options);
  if (chain_out) *chain_out = std::move(chain);
  return res;
}

TrackResult track_motion(const Chain& chain, const Motion& motion, const VectorQ& start,
                         const RetargetOptions& options) {
  const int frames = motion.frames();
  TrackResult t;
  t.root.resize(3, frames);
  t.angles.resize(chain.num_dofs(), frames);
  t.rms.resize(frames);
  RetargetOptions o = options;
  o.starts = 1;
  o.initial = start;
  double sum = 0.0;
  for (int f = 0; f < frames; ++f) {
    o.frame = f;
    const RetargetResult r = fit_initial_posture(chain, motion, ArmDimensions{}, o);
    t.root.col(f) = r.root;
    t.angles.col(f) = r.theta0;
    t.rms[f] = r.rms_residual;
    t.max_residual = std::max(t.max_residual, r.max_residual);
    t.clavicle_fixed = r.clavicle_fixed;
    sum += r.rms_residual;
    o.initial = r.theta0;
  }
  t.mean_rms = frames > 0 ? sum / frames : 0.0;
  return t;
}

Motion to_chain_frame(const Motion& motion, const Eigen::Vector3d& root) {
  Motion out = motion;
  out.positions.colwise() -= root;
  return out;
}

}  // namespace synergy::prep
