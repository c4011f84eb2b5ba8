#include <synergy/prep/synthetic_reaching.hpp>

#include <synergy/core/errors.hpp>

#include <cmath>
#include <cstdio>
#include <map>
#include <numbers>
#include <set>
#include <sstream>
#include <stdexcept>

#include <Eigen/Cholesky>

#include <synergy/core/kinematics.hpp>
#include <synergy/io/synthetic_csv.hpp>

namespace synergy::prep {
namespace {

constexpr double kDeg = std::numbers::pi / 180.0;
constexpr Role kRoles[5] = {Role::Clavicle, Role::Shoulder, Role::Elbow, Role::Wrist, Role::EndEffector};

/// splitmix64: a tiny, portable generator; streams are derived by hashing (seed, subject, trial).
struct Rng {
  std::uint64_t s;
  std::uint64_t next() {
    std::uint64_t z = (s += 0x9E3779B97F4A7C15ull);
    z = (z ^ (z >> 30)) * 0xBF58476D1CE4E5B9ull;
    z = (z ^ (z >> 27)) * 0x94D049BB133111EBull;
    return z ^ (z >> 31);
  }
  double uniform() { return static_cast<double>(next() >> 11) * (1.0 / 9007199254740992.0); }
  double uniform(double a, double b) { return a + (b - a) * uniform(); }
  double normal() {  // Box-Muller, one value per call
    const double u1 = 1.0 - uniform(), u2 = uniform();
    return std::sqrt(-2.0 * std::log(u1)) * std::cos(2.0 * std::numbers::pi * u2);
  }
};

Rng stream(std::uint64_t seed, std::uint64_t a, std::uint64_t b) {
  Rng r{seed};
  r.s ^= r.next() + a * 0xD1B54A32D192ED03ull;
  r.s ^= r.next() + b * 0x8CB92BA72F3D8DD7ull;
  r.next();
  return r;
}

/// Rest posture of the capture arm: upper arm hanging slightly forward, elbow flexed 35°.
VectorQ rest_posture(int n) {
  VectorQ q = VectorQ::Zero(n);
  q[3] = 10 * kDeg;   // shoulder flexion
  q[4] = 8 * kDeg;    // abduction
  q[6] = 35 * kDeg;   // elbow flexion
  q[7] = 40 * kDeg;   // pronation
  return q;
}

/// One IK frame: weighted DLS towards `goal`, null-space pull to `pref`, a few iterations.
void resolve(const Chain& chain, KinematicsWorkspace& ws, VectorQ& q, const Eigen::Vector3d& goal, const VectorQ& pref,
             const VectorQ& weight) {
  const int n = chain.num_dofs();
  for (int it = 0; it < 4; ++it) {
    forward_kinematics_and_jacobian(chain, ws, q);
    const Eigen::Vector3d e = goal - ws.end_effector;
    Jacobian jw = ws.jacobian;
    for (int k = 0; k < n; ++k) jw.col(k) *= weight[k];
    const Eigen::Matrix3d jjt = jw * jw.transpose() + 1e-4 * Eigen::Matrix3d::Identity();
    const Eigen::LDLT<Eigen::Matrix3d> ldlt(jjt);
    VectorQ dq = jw.transpose() * ldlt.solve(e);
    // Null-space posture term (weighted projector I − J_w⁺ J_w).
    VectorQ z = 0.05 * (pref - q);
    for (int k = 0; k < n; ++k) z[k] /= weight[k];
    const VectorQ proj = z - jw.transpose() * ldlt.solve(jw * z);
    dq += proj;
    for (int k = 0; k < n; ++k) dq[k] *= weight[k];
    q += dq;
    chain.clamp(q);
  }
}

}  // namespace

Chain capture_arm_chain(const ArmDimensions& dims) {
  if (const std::string e = dims.validate(); !e.empty()) throw ChainError("capture arm: " + e);
  const auto dof = [](const char* name, Eigen::Vector3d a, double lo, double hi) {
    return Dof{name, a, lo * kDeg, hi * kDeg};
  };
  const Eigen::Vector3d X = Eigen::Vector3d::UnitX(), Y = Eigen::Vector3d::UnitY(), Z = Eigen::Vector3d::UnitZ();
  std::vector<Joint> j;
  j.push_back({"clavicle", Role::Clavicle, Eigen::Vector3d::Zero(),
               {dof("elevation", -X, -10, 45), dof("protraction", Z, -25, 30), dof("axial", Y, -15, 30)}});
  j.push_back({"shoulder", Role::Shoulder, Eigen::Vector3d(0, -dims.clavicle, 0),
               {dof("flexion", -Y, -60, 180), dof("abduction", -X, -40, 180), dof("rotation", Z, -70, 90)}});
  j.push_back({"elbow", Role::Elbow, Eigen::Vector3d(0, 0, -dims.upper_arm),
               {dof("flexion", -Y, 0, 150), dof("pronation", Z, -80, 90), dof("carrying", X, -5, 15)}});
  j.push_back({"wrist", Role::Wrist, Eigen::Vector3d(0, 0, -dims.forearm),
               {dof("flexion", -Y, -70, 80), dof("deviation", X, -30, 20), dof("twist", Z, -10, 10)}});
  return Chain("capture_right_arm_12dof", std::move(j), Eigen::Vector3d(0, 0, -dims.hand));
}

std::string SyntheticReachingOptions::validate() const {
  const auto in = [](double v, double lo, double hi) { return std::isfinite(v) && v >= lo && v <= hi; };
  if (subjects < 1 || subjects > 99) return "subjects: " + std::to_string(subjects) + ": must be in [1, 99]";
  if (repetitions < 1 || repetitions > 100) return "repetitions: " + std::to_string(repetitions) + ": must be in [1, 100]";
  if (!in(rate_hz, 10, 1000)) return "rate_hz: " + std::to_string(rate_hz) + ": must be in [10, 1000]";
  if (!in(reach_duration, 0.2, 10)) return "reach_duration: " + std::to_string(reach_duration) + ": must be in [0.2, 10] s";
  if (!in(hold, 0, 5)) return "hold: " + std::to_string(hold) + ": must be in [0, 5] s";
  if (!in(noise, 0, 0.05)) return "noise: " + std::to_string(noise) + ": must be in [0, 0.05] m";
  if (!in(target_jitter, 0, 0.05)) return "target_jitter: " + std::to_string(target_jitter) + ": must be in [0, 0.05] m";
  if (!in(board_x, 0.1, 1.0)) return "board_x: " + std::to_string(board_x) + ": must be in [0.1, 1] m";
  if (!in(board_y, -1, 1) || !in(board_z, -1, 1)) return "board_y/board_z: must be in [-1, 1] m";
  if (!in(column_spacing, 0.01, 0.5) || !in(row_spacing, 0.01, 0.5)) return "spacing: must be in [0.01, 0.5] m";
  return {};
}

Eigen::Vector3d synthetic_board_target(const SyntheticReachingOptions& o, int target) {
  if (target < 1 || target > 12) throw InputError("board target " + std::to_string(target) + " outside 1..12");
  const int row = (target - 1) / 4, col = (target - 1) % 4;
  return {o.board_x, o.board_y + (1.5 - col) * o.column_spacing, o.board_z + (1 - row) * o.row_spacing};
}

ArmDimensions synthetic_subject_arm(const SyntheticReachingOptions& o, int subject) {
  Rng r = stream(o.seed, 1000 + static_cast<std::uint64_t>(subject), 0);
  const double stature = r.uniform(0.9, 1.1);
  ArmDimensions d;
  d.clavicle = r.uniform(0.15, 0.19);
  d.upper_arm *= stature;
  d.forearm *= stature;
  d.hand *= stature;
  return d;
}

std::vector<SegmentedMotion> generate_synthetic_reaching(const SyntheticReachingOptions& o) {
  if (const std::string e = o.validate(); !e.empty()) throw InputError("synthetic reaching: " + e);
  std::vector<SegmentedMotion> out;
  for (int s = 0; s < o.subjects; ++s) {
    const ArmDimensions dims = synthetic_subject_arm(o, s);
    const Chain chain = capture_arm_chain(dims);
    KinematicsWorkspace ws(chain);
    const int n = chain.num_dofs();
    const VectorQ rest = rest_posture(n);
    VectorQ weight = VectorQ::Ones(n);
    for (int k = 0; k < 3; ++k) weight[k] = 0.3;    // the clavicle moves little
    for (int k = 9; k < 12; ++k) weight[k] = 0.5;   // nor does the wrist
    forward_kinematics(chain, ws, rest);
    const Eigen::Vector3d rest_hand = ws.end_effector;
    char subject[16];
    std::snprintf(subject, sizeof subject, "P%02d", s + 1);
    int trial = 0;
    for (int rep = 0; rep < o.repetitions; ++rep)
      for (int t = 1; t <= 12; ++t) {
        ++trial;
        Rng r = stream(o.seed, static_cast<std::uint64_t>(s), static_cast<std::uint64_t>(trial));
        Eigen::Vector3d goal = synthetic_board_target(o, t);
        for (int c = 0; c < 3; ++c) goal[c] += o.target_jitter * r.normal();
        const double d_reach = o.reach_duration * r.uniform(0.8, 1.2);
        const double d_back = o.reach_duration * r.uniform(0.8, 1.2);
        const int n_reach = static_cast<int>(std::lround(d_reach * o.rate_hz));
        const int n_hold = static_cast<int>(std::lround(o.hold * o.rate_hz));
        const int n_back = static_cast<int>(std::lround(d_back * o.rate_hz));
        const int frames = n_reach + n_hold + 1 + n_back;
        SegmentedMotion sm;
        Motion& m = sm.motion;
        m.name = std::string(subject) + "_trial" + std::to_string(trial) + "_target" + std::to_string(t);
        m.rate_hz = o.rate_hz;
        m.resize(frames, {std::begin(kRoles), std::end(kRoles)});
        VectorQ q = rest;
        Eigen::Vector3d start = rest_hand, end = goal;
        int phase_begin = 0, phase_len = n_reach;
        for (int f = 0; f < frames; ++f) {
          if (f == n_reach + n_hold + 1) {
            forward_kinematics(chain, ws, q);
            start = ws.end_effector;
            end = rest_hand;
            phase_begin = f - 1;
            phase_len = n_back;
          }
          const double tau = std::clamp(static_cast<double>(f - phase_begin) / phase_len, 0.0, 1.0);
          const double sh = tau * tau * tau * (10 - 15 * tau + 6 * tau * tau);
          resolve(chain, ws, q, start + sh * (end - start), rest, weight);
          forward_kinematics(chain, ws, q);
          for (int p = 0; p < 5; ++p) {
            Eigen::Vector3d x = ws.point(p);
            for (int c = 0; c < 3; ++c) x[c] += o.noise * r.normal();
            m.point(f, p) = x;
          }
        }
        const int sw = n_reach + n_hold + 1;
        m.tags = {{"dataset", "synthetic"},       {"subject", subject},
                  {"trial", std::to_string(trial)}, {"target", std::to_string(t)},
                  {"switch_frames", std::to_string(sw)}};
        sm.task = *task_from_tags(m);
        out.push_back(std::move(sm));
      }
  }
  return out;
}

void write_synthetic_reaching_csv(std::ostream& out, const std::vector<SegmentedMotion>& trials,
                                  const SyntheticReachingOptions& o) {
  std::ostringstream parameters;
  parameters << "seed=" << o.seed << " subjects=" << o.subjects << " repetitions=" << o.repetitions
             << " rate_hz=" << o.rate_hz << " noise_m=" << o.noise;
  io::write_synthetic_reaching_csv(out, trials, parameters.str());
}

}  // namespace synergy::prep
