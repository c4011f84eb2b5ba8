// Deterministic random postures and chains for the core tests.
#pragma once

#include <cstdint>
#include <random>

#include <synergy/core/chain.hpp>

namespace synergy::testing {

/// Uniform doubles from a fixed-seed 64-bit Mersenne twister (its output is standardised, unlike
/// the standard distributions).
class TestRng {
 public:
  explicit TestRng(std::uint64_t seed) : engine_(seed) {}
  double uniform(double lo, double hi) {
    return lo + (hi - lo) * static_cast<double>(engine_() >> 11) * 0x1.0p-53;
  }
  Eigen::Vector3d vector(double scale) { return {uniform(-scale, scale), uniform(-scale, scale), uniform(-scale, scale)}; }

 private:
  std::mt19937_64 engine_;
};

/// A posture inside the chain's limits.
inline VectorQ random_posture(const Chain& chain, TestRng& rng) {
  VectorQ q(chain.num_dofs());
  for (int k = 0; k < chain.num_dofs(); ++k) q[k] = rng.uniform(chain.lower()[k], chain.upper()[k]);
  return q;
}

/// A chain of `joints` joints with 1–3 DoFs each, random offsets and random (non-unit) axes.
inline Chain random_chain(TestRng& rng, int joints) {
  std::vector<Joint> js;
  for (int j = 0; j < joints; ++j) {
    Joint joint;
    joint.name = "j" + std::to_string(j);
    joint.role = static_cast<Role>(j % 4);
    joint.offset = j == 0 ? Eigen::Vector3d::Zero() : rng.vector(0.3);
    const int dofs = 1 + static_cast<int>(rng.uniform(0, 2.999));
    for (int d = 0; d < dofs; ++d) joint.dofs.push_back({"d" + std::to_string(d), rng.vector(1.0) + Eigen::Vector3d(0.01, 0, 0), -2.5, 2.5});
    js.push_back(joint);
  }
  return Chain("random", std::move(js), rng.vector(0.2));
}

}  // namespace synergy::testing
