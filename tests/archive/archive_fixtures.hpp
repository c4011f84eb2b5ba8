// Run records built from real core syntheses, for the archive tests: a "captured" motion
// synthesised with one parameter vector and a run whose best parameters reproduce it approximately.
#pragma once

#include <gtest/gtest.h>
#include <unistd.h>

#include <cmath>
#include <filesystem>
#include <numbers>
#include <string>

#include <synergy/core/controller.hpp>
#include <synergy/core/distance.hpp>
#include <synergy/core/synergy_model.hpp>
#include <synergy/archive/archive.hpp>
#include <synergy/archive/run_record.hpp>

namespace synergy::testing {

/// A fresh, empty folder under the system temporary directory, removed by the destructor.
class TempDir {
 public:
  explicit TempDir(const std::string& tag) {
    path_ = std::filesystem::temp_directory_path() /
            ("synergy-" + tag + "-" + std::to_string(getpid()) + "-" + std::to_string(counter()++));
    std::filesystem::remove_all(path_);
    std::filesystem::create_directories(path_);
  }
  ~TempDir() {
    std::error_code ec;
    std::filesystem::remove_all(path_, ec);
  }
  const std::filesystem::path& path() const { return path_; }
  std::string file(const std::string& name) const { return (path_ / name).string(); }

 private:
  static int& counter() {
    static int c = 0;
    return c;
  }
  std::filesystem::path path_;
};

/// Commits without fsync: a test process never outlives its kernel, so durability against power
/// loss is not what these tests check (Archive.SizeAndCommitTimePerRun and the random kills do sync).
inline archive::CommitOptions no_sync() {
  archive::CommitOptions o;
  o.sync = false;
  return o;
}

inline VectorQ reach_start() {
  constexpr double deg = std::numbers::pi / 180.0;
  VectorQ q(7);
  q << 0, 0, 10 * deg, 10 * deg, 0, 80 * deg, 0;
  return q;
}

/// Reach forward-up, then switch at frame 90 to a second target beside it.
inline Task two_target_task(int variant) {
  const double dy = 0.02 * (variant % 5);
  return Task{{SubMovement{Eigen::Vector3d(0.35, -0.2 + dy, 0.05), -1},
               SubMovement{Eigen::Vector3d(0.3, -0.05 + dy, 0.15), 90}}};
}

/// A "captured" motion: the SC model at known parameters (what a fit should recover).
inline Motion captured_motion(int variant, int frames) {
  const Chain chain = default_arm_chain();
  const auto model = make_synergy_model("SC");
  const int n = chain.num_dofs();
  Params p = model->neutral(n);
  for (int k = 0; k < n; ++k) p[k] = 0.8 + 0.05 * k;
  p[n] = 2.0;
  p[n + 1] = 6.0;
  auto ik = make_ik_optimiser("DLS");
  Motion m = synthesize_frames(chain, reach_start(), two_target_task(variant), *ik, *model, p, {}, frames);
  m.name = "captured-" + std::to_string(variant);
  m.tags["subject"] = "synthetic";
  m.tags["variant"] = std::to_string(variant);
  return m;
}

/// A complete RunRecord filled from a real synthesis (what a sweep stores for one fit).
inline archive::RunRecord real_run(const std::string& id, int variant, int frames = 150, int generations = 40) {
  const Chain chain = default_arm_chain();
  const auto model = make_synergy_model("SC");
  const int n = chain.num_dofs();
  archive::RunRecord r;
  r.run_id = id;
  r.cell = {"SC",
            "DLS",
            "annealer",
            "captured-" + std::to_string(variant),
            1000u + static_cast<unsigned>(variant),
            archive::RunRole::Fit, {}, {{"group", "per_motion"}, {"repetition", std::to_string(variant % 3)}}};
  r.stop_reason = "stable";
  r.wall_time_s = 1.25 + variant;
  r.evaluations = 100 * generations;
  r.model = model->name();
  r.best_parameters = model->neutral(n);
  for (int k = 0; k < n; ++k) r.best_parameters[k] = 0.7 + 0.03 * k + 0.001 * variant;
  r.best_parameters[n] = 1.5;
  r.best_parameters[n + 1] = 5.0 + 0.1 * variant;
  r.parameter_names = model->parameter_names(n);
  model->bounds(n, r.parameter_lower, r.parameter_upper);
  for (int g = 0; g < generations; ++g) {
    const double best = 0.05 / (1.0 + g) + 0.001 * variant;
    r.history.push_back(
        {g, 100 * (g + 1), best, 1.5 * best, 3.0 * best, 0.5 / (1.0 + 0.1 * g), 0.1 * std::exp(-0.05 * g)});
  }
  r.ik = "DLS";
  r.ik_options.dls_gain = 3.5;
  r.ik_options.dls_damping = 0.03;
  r.controller.rate_hz = 100.0;
  r.controller.reach_tolerance = 0.004;

  archive::SynthesisRecord s;
  s.motion_id = "captured-" + std::to_string(variant);
  s.chain = archive::chain_record(chain);
  s.theta0 = reach_start();
  s.task = two_target_task(variant);
  s.frames = frames;
  auto ik = make_ik_optimiser(r.ik, r.ik_options);
  SynthesisSummary summary;
  const VectorQ q0 = s.theta0;
  s.motion = synthesize_frames(chain, q0, s.task, *ik, *model, r.best_parameters, r.controller, frames, &summary);
  s.stop_reason = std::string(stop_reason_name(summary.stop));
  s.held_from_frame = summary.held_from_frame;
  s.final_error = summary.final_error;
  s.distance = distance(s.motion, captured_motion(variant, frames));
  r.best_distance = s.distance;
  r.syntheses.push_back(std::move(s));
  return r;
}

/// Exact equality of two Eigen arrays (sizes and every coefficient), with the first difference.
template <typename A, typename B>
::testing::AssertionResult same_array(const A& a, const B& b) {
  if (a.rows() != b.rows() || a.cols() != b.cols())
    return ::testing::AssertionFailure() << "shapes " << a.rows() << "x" << a.cols() << " and " << b.rows() << "x"
                                         << b.cols();
  for (Eigen::Index j = 0; j < a.cols(); ++j)
    for (Eigen::Index i = 0; i < a.rows(); ++i)
      if (!(a(i, j) == b(i, j)))
        return ::testing::AssertionFailure() << "(" << i << "," << j << "): " << a(i, j) << " vs " << b(i, j);
  return ::testing::AssertionSuccess();
}

inline void expect_same_motion(const Motion& a, const Motion& b) {
  EXPECT_EQ(a.name, b.name);
  EXPECT_EQ(a.rate_hz, b.rate_hz);
  EXPECT_EQ(a.roles, b.roles);
  EXPECT_TRUE(same_array(a.positions, b.positions));
  EXPECT_TRUE(same_array(a.angles, b.angles));
  EXPECT_EQ(a.dof_names, b.dof_names);
  EXPECT_EQ(a.tags, b.tags);
}

/// Field-by-field equality, exact for doubles (the archive stores IEEE doubles verbatim).
inline void expect_same_run(const archive::RunRecord& a, const archive::RunRecord& b) {
  EXPECT_EQ(a.fingerprint, b.fingerprint);
  EXPECT_EQ(a.run_id, b.run_id);
  EXPECT_EQ(a.cell.model, b.cell.model);
  EXPECT_EQ(a.cell.ik, b.cell.ik);
  EXPECT_EQ(a.cell.searcher, b.cell.searcher);
  EXPECT_EQ(a.cell.training_set, b.cell.training_set);
  EXPECT_EQ(a.cell.seed, b.cell.seed);
  EXPECT_EQ(a.cell.extra, b.cell.extra);
  EXPECT_EQ(a.status, b.status);
  EXPECT_EQ(a.message, b.message);
  EXPECT_EQ(a.stop_reason, b.stop_reason);
  EXPECT_EQ(a.wall_time_s, b.wall_time_s);
  EXPECT_EQ(a.evaluations, b.evaluations);
  EXPECT_EQ(a.model, b.model);
  EXPECT_TRUE(same_array(a.best_parameters, b.best_parameters));
  EXPECT_EQ(a.parameter_names, b.parameter_names);
  EXPECT_TRUE(same_array(a.parameter_lower, b.parameter_lower));
  EXPECT_TRUE(same_array(a.parameter_upper, b.parameter_upper));
  EXPECT_EQ(a.best_distance, b.best_distance);
  ASSERT_EQ(a.history.size(), b.history.size());
  for (size_t i = 0; i < a.history.size(); ++i) {
    const auto &x = a.history[i], &y = b.history[i];
    EXPECT_TRUE(x.generation == y.generation && x.evaluations == y.evaluations && x.best == y.best &&
                x.mean == y.mean && x.worst == y.worst && x.acceptance_rate == y.acceptance_rate &&
                x.step_size == y.step_size)
        << "generation " << i;
  }
  EXPECT_EQ(a.ik, b.ik);
  EXPECT_EQ(a.ik_options.jt_gain, b.ik_options.jt_gain);
  EXPECT_EQ(a.ik_options.njt_speed, b.ik_options.njt_speed);
  EXPECT_EQ(a.ik_options.svd_gain, b.ik_options.svd_gain);
  EXPECT_EQ(a.ik_options.svd_min_singular, b.ik_options.svd_min_singular);
  EXPECT_EQ(a.ik_options.dls_gain, b.ik_options.dls_gain);
  EXPECT_EQ(a.ik_options.dls_damping, b.ik_options.dls_damping);
  EXPECT_EQ(a.host, b.host);
  EXPECT_EQ(a.rank, b.rank);
  EXPECT_EQ(a.evaluation, b.evaluation);
  EXPECT_EQ(a.simd_isa, b.simd_isa);
  EXPECT_EQ(a.batch_lanes, b.batch_lanes);
  EXPECT_EQ(std::isnan(a.search_distance), std::isnan(b.search_distance));
  if (!std::isnan(a.search_distance)) {
    EXPECT_EQ(a.search_distance, b.search_distance);
  }
  EXPECT_EQ(a.warm_start, b.warm_start);
  EXPECT_EQ(a.controller.reach_tolerance, b.controller.reach_tolerance);
  EXPECT_EQ(a.controller.clamp_limits, b.controller.clamp_limits);
  EXPECT_EQ(a.controller.hold_on_reach, b.controller.hold_on_reach);
  EXPECT_EQ(a.controller.max_frames, b.controller.max_frames);
  EXPECT_EQ(a.controller.stall_speed, b.controller.stall_speed);
  EXPECT_EQ(a.controller.stall_frames, b.controller.stall_frames);
  ASSERT_EQ(a.syntheses.size(), b.syntheses.size());
  for (size_t i = 0; i < a.syntheses.size(); ++i) {
    const auto &x = a.syntheses[i], &y = b.syntheses[i];
    EXPECT_EQ(x.motion_id, y.motion_id);
    EXPECT_EQ(x.chain.text, y.chain.text);
    EXPECT_EQ(x.chain.joint_names, y.chain.joint_names);
    EXPECT_EQ(x.chain.joint_roles, y.chain.joint_roles);
    ASSERT_EQ(x.chain.joint_offsets.size(), y.chain.joint_offsets.size());
    for (size_t j = 0; j < x.chain.joint_offsets.size(); ++j)
      EXPECT_TRUE(same_array(x.chain.joint_offsets[j], y.chain.joint_offsets[j]));
    EXPECT_EQ(x.chain.dof_joint, y.chain.dof_joint);
    EXPECT_EQ(x.chain.dof_names, y.chain.dof_names);
    ASSERT_EQ(x.chain.dof_axes.size(), y.chain.dof_axes.size());
    for (size_t j = 0; j < x.chain.dof_axes.size(); ++j)
      EXPECT_TRUE(same_array(x.chain.dof_axes[j], y.chain.dof_axes[j]));
    EXPECT_EQ(x.chain.dof_lower, y.chain.dof_lower);
    EXPECT_EQ(x.chain.dof_upper, y.chain.dof_upper);
    EXPECT_TRUE(same_array(x.chain.end_offset, y.chain.end_offset));
    EXPECT_TRUE(same_array(x.theta0, y.theta0));
    ASSERT_EQ(x.task.targets.size(), y.task.targets.size());
    for (size_t k = 0; k < x.task.targets.size(); ++k) {
      EXPECT_TRUE(same_array(x.task.targets[k].target, y.task.targets[k].target));
      EXPECT_EQ(x.task.targets[k].begin_frame, y.task.targets[k].begin_frame);
    }
    EXPECT_EQ(x.frames, y.frames);
    EXPECT_EQ(x.rate_hz, y.rate_hz);
    EXPECT_EQ(x.distance, y.distance);
    EXPECT_EQ(x.stop_reason, y.stop_reason);
    EXPECT_EQ(x.held_from_frame, y.held_from_frame);
    EXPECT_EQ(x.final_error, y.final_error);
    expect_same_motion(x.motion, y.motion);
  }
}

}  // namespace synergy::testing
