// The batched kernel's inputs, shared by core/batch_scorer.cpp and the per-instruction-set
// kernels (core/batch_kernel_*.cpp, each one core/batch_kernel.inl built with its own flags).
// Plain data only: no Eigen in the kernels, whose inline code must not be shared between objects
// built for different instruction sets.
#pragma once

namespace synergy::batch_detail {

// core/types.hpp's and core/chain.hpp's limits, restated so that no Eigen header is included here
// (batch_scorer.cpp checks that they agree).
inline constexpr int kMaxDofs = 24, kMaxJoints = 8, kRoleCount = 5;

enum class Ik { JT, NJT, SVD, DLS };
enum class Gain { Shared, PerDof, Full };
enum class Time { Constant, SharedSigmoid, PerDofSigmoid, MinJerk, Bell, PerDofBell };

/// The scalar PseudoInverse on one lane: J (3×n, column-major), ΔX, into v; false on a failure.
using SvdLane = bool (*)(const double* jacobian, const double* dx, double* v, int n, double gain,
                         double min_singular);

inline constexpr int kMaxTargets = 64;  ///< targets of one task the kernel takes (checked)
inline constexpr int kMaxLanes = 8;     ///< the widest kernel's lanes (AVX-512)

struct Setup {
  // The chain (core/kinematics.cpp's forward kinematics).
  int n = 0, joints = 0;
  double offset[kMaxJoints][3] = {};
  int first_dof[kMaxJoints + 1] = {};
  double axis[kMaxDofs][3] = {};
  int aligned[kMaxDofs] = {};
  int joint_of_dof[kMaxDofs] = {};
  double lower[kMaxDofs] = {}, upper[kMaxDofs] = {};
  double end_offset[3] = {};
  double theta0[kMaxDofs] = {};  ///< already clamped when clamp_limits
  // The distance: chain point → captured point, by role.
  int pairs = 0;
  int pair_point[kRoleCount] = {}, pair_captured[kRoleCount] = {};
  const double* captured = nullptr;  ///< 3 × (frames · captured_points), column-major
  int captured_points = 0;
  int frames = 0;
  // The task.
  int targets = 0;
  double target[kMaxTargets][3] = {};
  int begin_frame[kMaxTargets] = {};
  // The controller options.
  double dt = 0.01, tolerance = 0.005;
  bool clamp = true, hold = true;
  // The optimiser.
  Ik ik = Ik::JT;
  double gain = 1.0, extra = 0.0;  ///< JT λ | NJT ω | SVD λ, σ_min | DLS λ, μ
  SvdLane svd_lane = nullptr;
  // The model: parameters gains, then offsets, then slopes (bells: onsets, then durations;
  // core/synergy_model.hpp).
  Gain gain_kind = Gain::Shared;
  Time time_kind = Time::Constant;
};

/// Scores `lanes` vectors: lane_params[i * lanes + l] is parameter i of lane l; out[l] the distance.
void run_generic(const Setup& s, const double* lane_params, double* out);
void run_avx2(const Setup& s, const double* lane_params, double* out);
void run_avx512(const Setup& s, const double* lane_params, double* out);

}  // namespace synergy::batch_detail
