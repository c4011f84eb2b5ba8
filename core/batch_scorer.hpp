// Batched scoring: K parameter vectors of one model synthesise one captured motion in lockstep
// (scoring mode, core/controller.hpp's loop), structure of arrays, one SIMD lane per vector, with
// the paper's distance accumulated frame by frame and nothing stored. Every searcher evaluates
// many vectors on the same motion, so they share the frame loop; the per-lane state (active
// target, hold, numerical failure) keeps each lane the controller's own trajectory.
//
// Exactness. A lane computes what Controller::run + score_against compute, in the same order of
// operations, with three differences of rounding only: sin and cos are polynomials (Cody–Waite
// reduction to [−π/4, π/4], Taylor terms to degree 15/16, within 2 ulp of libm), e^x for the
// sigmoid likewise (degree 13 on [−ln2/2, ln2/2]), and the 3×3 solves of SVD and DLS are closed-form
// Cholesky factorisations. Lanes never mix: the kernel is built with -ffp-contract=off and uses only
// IEEE-exact +, −, ×, ÷ and √, so a lane's result is bit-identical whichever vectors share its
// batch, for any batch size, thread count and instruction set (generic, AVX2 or AVX-512 builds of
// the same kernel; tests/core/batch_scorer_test.cpp checks all of it).
//
// Coverage. Every ComposedModel ("GAIN-TIME": MA/MB/MF × phiA/phiB/phiC/phiMJ/phiBell/phiBellC,
// so SA–SD) and the four built-in optimisers (IkOptimiser::batch_form). SVD lanes close to a
// singularity, where the scalar optimiser truncates singular values, are computed by the scalar
// PseudoInverse itself, lane by lane. Other models and optimisers (Python, tabulated,
// user-registered) keep the scalar path: BatchScorer::supports says which.
#pragma once

#include <memory>
#include <string_view>
#include <vector>

#include <Eigen/Core>

#include <synergy/core/chain.hpp>
#include <synergy/core/controller.hpp>
#include <synergy/core/ik_optimiser.hpp>
#include <synergy/core/motion.hpp>
#include <synergy/core/synergy_model.hpp>
#include <synergy/core/task.hpp>

namespace synergy {

/// The instruction sets the batched kernel is built for. Generic is the build's baseline (SSE2 on
/// x86-64), so it runs everywhere; the others are chosen at run time when the CPU has them.
enum class SimdIsa { Generic = 0, Avx2 = 1, Avx512 = 2 };

/// The most lanes any instruction set's kernel has (AVX-512's 8).
inline constexpr int kMaxBatchLanes = 8;

std::string_view simd_isa_name(SimdIsa isa);
/// Lanes per batch: one register of doubles, 2 (generic: SSE2), 4 (AVX2) or 8 (AVX-512).
int simd_lanes(SimdIsa isa);
/// Whether this build has the kernel for `isa` and this CPU can run it.
bool simd_isa_available(SimdIsa isa);
/// The widest available instruction set, or the one SYNERGY_SIMD names ("generic", "avx2",
/// "avx512"); an unknown or unavailable name throws InputError, naming the variable.
SimdIsa default_simd_isa();

namespace batch_detail {
struct Setup;
}

/// Scores parameter vectors against one captured motion, K at a time. Holds only preallocated
/// state: build one per thread and training motion, then score() never allocates.
class BatchScorer {
 public:
  /// True when the batched kernel covers this optimiser and model.
  static bool supports(const IkOptimiser& optimiser, const SynergyModel& model);

  /// As score_against's arguments: options.rate_hz must be captured.rate_hz. Throws InputError
  /// on what score_against refuses, and when supports() is false.
  BatchScorer(const Chain& chain, const Motion& captured, const VectorQ& theta0, const Task& task,
              const IkOptimiser& optimiser, const SynergyModel& model, const ControllerOptions& options,
              SimdIsa isa = default_simd_isa());
  ~BatchScorer();
  /// A copy scores the same motion with its own buffers (one per thread).
  BatchScorer(const BatchScorer& other);
  BatchScorer& operator=(const BatchScorer& other);
  BatchScorer(BatchScorer&&) noexcept;
  BatchScorer& operator=(BatchScorer&&) noexcept;

  SimdIsa isa() const { return isa_; }
  int lanes() const { return lanes_; }
  int parameter_count() const { return parameter_count_; }

  /// The paper's distance (m) for each column of `params` (parameter_count() rows, any number of
  /// columns, within the model's bounds as the objective clamps them) into out[0 .. cols−1]; +inf
  /// for a vector that is not finite or whose synthesis fails numerically. What score_against
  /// returns, up to the rounding described above.
  void score(const Eigen::Ref<const Eigen::MatrixXd>& params, double* out);

 private:
  SimdIsa isa_;
  int lanes_;
  int parameter_count_;
  std::unique_ptr<batch_detail::Setup> setup_;
  std::vector<double> lane_params_;  ///< parameter_count × lanes, lane-minor
};

}  // namespace synergy
