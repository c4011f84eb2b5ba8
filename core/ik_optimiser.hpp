// IK optimisers O(J, ΔX): joint velocities that move the end effector towards ΔX = target − x_ee.
// The controller integrates ΔΘ = dt · φ(t) ⊙ (M · O(J, ΔX)). Built in (paper section 2):
//   JT   λ·JᵀΔX                      Jacobian transpose
//   NJT  ω·JᵀΔX / ‖JᵀΔX‖              normalised transpose: fixed joint-space speed ω (rad/s)
//   SVD  λ·J⁺ΔX                      pseudo-inverse, singular values below σ_min truncated
//   DLS  λ·Jᵀ(JJᵀ + μ²I)⁻¹ΔX          damped least squares
// Users add optimisers by subclassing IkOptimiser and registering a factory under a name.
#pragma once

#include <functional>
#include <memory>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include <Eigen/Core>

#include <synergy/core/options.hpp>
#include <synergy/core/types.hpp>

namespace synergy {

/// Every option that changes an optimiser's trajectory. Defaults make SA with g = 1 cover about
/// 95% of a 0.4 m reach in about 1 s with each built-in optimiser (tests/core/controller_test.cpp).
struct IkOptions {
  double jt_gain = 18.0;            ///< JT λ in 1/(s·m²), so λ·JᵀΔX is in rad/s
  double njt_speed = 0.8;           ///< NJT ω: joint-space speed in rad/s
  double svd_gain = 3.0;            ///< SVD λ (1/s): task-space error decays as e^(−λt)
  double svd_min_singular = 1e-2;   ///< SVD truncation: σ_i < σ_min are treated as zero (m/rad)
  double dls_gain = 3.0;            ///< DLS λ (1/s)
  double dls_damping = 0.02;        ///< DLS μ (metres)

  /// Empty when valid, otherwise "field: value: reason".
  std::string validate() const;
};

/// IkOptions' fields (core/options.hpp).
template <class V, class O>
  requires std::same_as<std::remove_const_t<O>, IkOptions>
void describe_options(V& v, O& o) {
  v.real(o.jt_gain, {"jt_gain", "1/(s·m²)", "JT gain λ in O = λ·JᵀΔX", Range::positive()});
  v.real(o.njt_speed, {"njt_speed", "rad/s", "NJT joint-space speed ω in O = ω·JᵀΔX/‖JᵀΔX‖", Range::positive()});
  v.real(o.svd_gain, {"svd_gain", "1/s", "SVD gain λ in O = λ·J⁺ΔX", Range::positive()});
  v.real(o.svd_min_singular,
         {"svd_min_singular", "m/rad", "SVD truncation: singular values below it count as zero", Range::non_negative()});
  v.real(o.dls_gain, {"dls_gain", "1/s", "DLS gain λ in O = λ·Jᵀ(JJᵀ + μ²I)⁻¹ΔX", Range::positive()});
  v.real(o.dls_damping, {"dls_damping", "m", "DLS damping μ", Range::non_negative()});
}

/// How the batched kernel (core/batch_scorer.hpp) computes a built-in optimiser: its law and its
/// constants (JT λ; NJT ω; SVD λ and σ_min; DLS λ and μ).
struct BatchIkForm {
  enum class Kind { JT, NJT, SVD, DLS };
  Kind kind = Kind::JT;
  double gain = 0.0;
  double extra = 0.0;
};

/// Interface of an IK optimiser. Implementations must be stateless during velocities() apart from
/// preallocated members, so one instance per thread is enough and calls never allocate.
class IkOptimiser {
 public:
  virtual ~IkOptimiser() = default;
  virtual std::string name() const = 0;
  /// Joint velocities v (size J.cols()) for Jacobian J and task-space error dx. Returns false on
  /// a numerical failure (non-finite result); v is then zero.
  virtual bool velocities(const Jacobian& jacobian, const Eigen::Vector3d& dx, VectorQ& v) = 0;
  /// The batched kernel's form of this optimiser; nullopt (the default, for user optimisers) keeps
  /// every evaluation on the scalar path.
  virtual std::optional<BatchIkForm> batch_form() const { return std::nullopt; }
};

class JacobianTranspose final : public IkOptimiser {
 public:
  explicit JacobianTranspose(double gain) : gain_(gain) {}
  std::string name() const override { return "JT"; }
  bool velocities(const Jacobian& jacobian, const Eigen::Vector3d& dx, VectorQ& v) override;
  std::optional<BatchIkForm> batch_form() const override { return BatchIkForm{BatchIkForm::Kind::JT, gain_, 0.0}; }

 private:
  double gain_;
};

class NormalisedTranspose final : public IkOptimiser {
 public:
  explicit NormalisedTranspose(double speed) : speed_(speed) {}
  std::string name() const override { return "NJT"; }
  bool velocities(const Jacobian& jacobian, const Eigen::Vector3d& dx, VectorQ& v) override;
  std::optional<BatchIkForm> batch_form() const override { return BatchIkForm{BatchIkForm::Kind::NJT, speed_, 0.0}; }

 private:
  double speed_;
};

/// λ·J⁺ΔX through the 3×3 Gram matrix JJᵀ = U Σ² Uᵀ: J⁺ΔX = Jᵀ U Σ⁻² Uᵀ ΔX, which equals the
/// SVD pseudo-inverse exactly; when every σ_i ≥ σ_min it is computed as Jᵀ (JJᵀ)⁻¹ΔX by Cholesky.
class PseudoInverse final : public IkOptimiser {
 public:
  PseudoInverse(double gain, double min_singular) : gain_(gain), min_singular_(min_singular) {}
  std::string name() const override { return "SVD"; }
  bool velocities(const Jacobian& jacobian, const Eigen::Vector3d& dx, VectorQ& v) override;
  std::optional<BatchIkForm> batch_form() const override { return BatchIkForm{BatchIkForm::Kind::SVD, gain_, min_singular_}; }

 private:
  double gain_;
  double min_singular_;
};

class DampedLeastSquares final : public IkOptimiser {
 public:
  DampedLeastSquares(double gain, double damping) : gain_(gain), damping_(damping) {}
  std::string name() const override { return "DLS"; }
  bool velocities(const Jacobian& jacobian, const Eigen::Vector3d& dx, VectorQ& v) override;
  std::optional<BatchIkForm> batch_form() const override { return BatchIkForm{BatchIkForm::Kind::DLS, gain_, damping_}; }

 private:
  double gain_;
  double damping_;
};

using IkFactory = std::function<std::unique_ptr<IkOptimiser>(const IkOptions&)>;

/// Registers an optimiser under `name` (case-sensitive). Re-registering a name replaces it.
void register_ik_optimiser(const std::string& name, IkFactory factory);
/// Names of every registered optimiser, sorted.
std::vector<std::string> ik_optimiser_names();
/// Creates a registered optimiser; throws InputError naming unknown names or bad options.
std::unique_ptr<IkOptimiser> make_ik_optimiser(std::string_view name, const IkOptions& options = {});

}  // namespace synergy
