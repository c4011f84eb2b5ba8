#include <synergy/core/ik_optimiser.hpp>

#include <synergy/core/errors.hpp>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <stdexcept>

#include <Eigen/Cholesky>
#include <Eigen/Eigenvalues>

#include <synergy/core/registry.hpp>
#include <synergy/core/validation.hpp>

namespace synergy {
namespace {

bool finish(VectorQ& v) {
  if (v.allFinite()) return true;
  v.setZero();
  return false;
}

FactoryRegistry<IkFactory>& registry() {
  static FactoryRegistry<IkFactory> r;
  static const bool built_in = [] {
    r.add_builtin("JT", [](const IkOptions& o) { return std::make_unique<JacobianTranspose>(o.jt_gain); });
    r.add_builtin("NJT", [](const IkOptions& o) { return std::make_unique<NormalisedTranspose>(o.njt_speed); });
    r.add_builtin("SVD", [](const IkOptions& o) { return std::make_unique<PseudoInverse>(o.svd_gain, o.svd_min_singular); });
    r.add_builtin("DLS", [](const IkOptions& o) { return std::make_unique<DampedLeastSquares>(o.dls_gain, o.dls_damping); });
    return true;
  }();
  (void)built_in;
  return r;
}

}  // namespace

std::string IkOptions::validate() const { return check_option_ranges(*this); }

bool JacobianTranspose::velocities(const Jacobian& jacobian, const Eigen::Vector3d& dx, VectorQ& v) {
  v.noalias() = gain_ * (jacobian.transpose() * dx);
  return finish(v);
}

bool NormalisedTranspose::velocities(const Jacobian& jacobian, const Eigen::Vector3d& dx, VectorQ& v) {
  v.noalias() = jacobian.transpose() * dx;
  const double norm = v.norm();
  // At the target (or a singular pose where JᵀΔX vanishes) the direction is undefined: stand still.
  if (!(norm > 1e-300)) {
    v.setZero();
    return std::isfinite(norm);
  }
  v *= speed_ / norm;
  return finish(v);
}

bool PseudoInverse::velocities(const Jacobian& jacobian, const Eigen::Vector3d& dx, VectorQ& v) {
  // J⁺ΔX = Jᵀ (JJᵀ)⁺ ΔX, exactly the SVD pseudo-inverse: JJᵀ = U Σ² Uᵀ shares U with J = U Σ Vᵀ.
  const Eigen::Matrix3d gram = jacobian * jacobian.transpose();
  const double min_sq = min_singular_ * min_singular_;
  Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d> eig;
  eig.computeDirect(gram, Eigen::EigenvaluesOnly);
  Eigen::Vector3d y;
  // computeDirect's eigenvalues decide only which route to take; the solve itself is exact.
  if (eig.eigenvalues().minCoeff() > 4.0 * min_sq) {
    Eigen::LLT<Eigen::Matrix3d> llt(gram);
    if (llt.info() != Eigen::Success) {
      v.setZero();
      return false;
    }
    y = llt.solve(dx);
  } else {
    // Near a singularity: truncate singular values below σ_min (1/σ² → 0), as a truncated SVD.
    eig.compute(gram);
    const Eigen::Vector3d lambda = eig.eigenvalues();
    Eigen::Vector3d inv = Eigen::Vector3d::Zero();
    for (int i = 0; i < 3; ++i)
      if (lambda[i] >= min_sq && lambda[i] > 0.0) inv[i] = 1.0 / lambda[i];
    const Eigen::Matrix3d& u = eig.eigenvectors();
    y.noalias() = u * inv.asDiagonal() * (u.transpose() * dx);
  }
  v.noalias() = gain_ * (jacobian.transpose() * y);
  return finish(v);
}

bool DampedLeastSquares::velocities(const Jacobian& jacobian, const Eigen::Vector3d& dx, VectorQ& v) {
  Eigen::Matrix3d gram = jacobian * jacobian.transpose();
  gram.diagonal().array() += damping_ * damping_;
  Eigen::LLT<Eigen::Matrix3d> llt(gram);
  if (llt.info() != Eigen::Success) {
    v.setZero();
    return false;
  }
  const Eigen::Vector3d y = llt.solve(dx);
  v.noalias() = gain_ * (jacobian.transpose() * y);
  return finish(v);
}

void register_ik_optimiser(const std::string& name, IkFactory factory) {
  registry().add(name, std::move(factory), "register_ik_optimiser");
}

std::vector<std::string> ik_optimiser_names() { return registry().names(); }

std::unique_ptr<IkOptimiser> make_ik_optimiser(std::string_view name, const IkOptions& options) {
  if (const std::string err = options.validate(); !err.empty())
    throw InputError("IK options: " + err);
  const IkFactory factory = registry().find(name);
  if (!factory)
    throw InputError("unknown IK optimiser '" + std::string(name) + "' (known: " + registry().known() + ")");
  return factory(options);
}

}  // namespace synergy
