// The project's own SYNTHETIC reaching set (never captured data): rest → target → rest movements to a
// 3×4 board, with minimum-jerk hand paths x(τ) = x0 + (x1 − x0)(10τ³ − 15τ⁴ + 6τ⁵) (Flash & Hogan
// 1985) resolved frame by frame on a 12-DoF capture arm (clavicle, shoulder, elbow, wrist, 3 DoFs
// each; not the 7-DoF synthesis chain) by weighted damped least squares with a null-space pull to
// a rest posture, per-subject anthropometry and Gaussian marker noise. Deterministic for a seed.
// File format: io/synthetic_csv.hpp.
#pragma once

#include <cstdint>
#include <ostream>
#include <string>
#include <string_view>
#include <vector>

#include <synergy/core/chain.hpp>
#include <synergy/core/task.hpp>

namespace synergy::prep {

/// The 12-DoF capture arm (right side): clavicle elevation/protraction/axial rotation, shoulder
/// flexion/abduction/rotation, elbow flexion/pronation/carrying angle, wrist flexion/deviation/twist.
Chain capture_arm_chain(const ArmDimensions& dims);

struct SyntheticReachingOptions {
  std::uint64_t seed = 20240607;  ///< every random draw derives from it (splitmix64 streams)
  int subjects = 4;
  int repetitions = 1;            ///< per target and subject
  double rate_hz = 100.0;
  double reach_duration = 1.0;    ///< mean duration of a reach and of a return (s); ±20 % per trial
  double hold = 0.15;             ///< still time at the target before returning (s)
  double noise = 0.0015;          ///< marker noise, standard deviation per coordinate (m)
  double target_jitter = 0.01;    ///< pointing imprecision at the target, per coordinate (m)
  /// Board in the trunk frame (root = sterno-clavicular point): distance in front, centre height.
  double board_x = 0.45;
  double board_z = 0.0;
  double board_y = -0.17;         ///< lateral centre (the nominal right shoulder)
  double column_spacing = 0.10;   ///< target 1 is the top-left (+y) one, 4 top-right
  double row_spacing = 0.14;      ///< rows 1–4 top, 5–8 middle, 9–12 bottom
  std::string validate() const;
};

/// Board target t (1..12) in the trunk frame.
Eigen::Vector3d synthetic_board_target(const SyntheticReachingOptions& options, int target);

/// Subject s's arm (0-based): the default arm scaled by a stature factor in [0.9, 1.1] and a
/// clavicle in [0.15, 0.19] m, drawn from the seed.
ArmDimensions synthetic_subject_arm(const SyntheticReachingOptions& options, int subject);

/// Every trial (subject × target × repetition) as a motion with roles Clavicle, Shoulder, Elbow,
/// Wrist, EndEffector and the task [target, rest] switching at the return's first frame. Tags:
/// dataset = "synthetic", subject ("P01" …), trial, target, switch_frames. Throws
/// InputError for bad options.
std::vector<SegmentedMotion> generate_synthetic_reaching(const SyntheticReachingOptions& options = {});

/// Writes the trials in the set's CSV format (io/synthetic_csv.hpp), the options on its second
/// comment line.
void write_synthetic_reaching_csv(std::ostream& out, const std::vector<SegmentedMotion>& trials,
                                  const SyntheticReachingOptions& options);

}  // namespace synergy::prep
