#include <synergy/core/controller.hpp>

#include <numbers>

#include <gtest/gtest.h>

#include <synergy/core/distance.hpp>
#include <synergy/core/speed_profile.hpp>
#include <synergy/core/errors.hpp>

#include <algorithm>
#include <cmath>

namespace synergy {
namespace {

constexpr double kDeg = std::numbers::pi / 180.0;

/// Elbow flexed, hand in front of the waist: the start posture of the reach tests.
VectorQ start_posture() {
  VectorQ q(7);
  q << 0, 0, 10 * kDeg, 10 * kDeg, 0, 80 * kDeg, 0;
  return q;
}

Eigen::Vector3d hand_at(const Chain& chain, const VectorQ& q) {
  KinematicsWorkspace ws(chain);
  forward_kinematics(chain, ws, q);
  return ws.end_effector;
}

Task reach(const Eigen::Vector3d& target) { return Task{{SubMovement{target, -1}}}; }

/// Fraction of the start-to-target distance covered at each frame.
double covered(const Motion& m, int frame, const Eigen::Vector3d& start, const Eigen::Vector3d& target) {
  return 1.0 - (m.end_effector(frame) - target).norm() / (target - start).norm();
}

TEST(Controller, DefaultsCoverAbout95PercentOfA40cmReachInAboutOneSecond) {
  const Chain chain = default_arm_chain();
  const VectorQ q0 = start_posture();
  const Eigen::Vector3d start = hand_at(chain, q0);
  const auto sa = make_synergy_model("SA");
  const Params g1 = Params::Ones(1);
  // Three 0.4 m reaches: up, forward-up, across the body.
  const std::vector<Eigen::Vector3d> dirs{{0, 0, 1}, Eigen::Vector3d(0.5, 0, 0.85).normalized(),
                                          Eigen::Vector3d(0.2, 0.7, 0.68).normalized()};
  for (const char* name : {"JT", "NJT", "SVD", "DLS"}) {
    auto ik = make_ik_optimiser(name);
    double at_half = 0, at_one = 0;
    for (const auto& d : dirs) {
      const Eigen::Vector3d target = start + 0.4 * d;
      const Motion m = synthesize_frames(chain, q0, reach(target), *ik, *sa, g1, {}, 101);
      at_half += covered(m, 50, start, target) / 3;
      at_one += covered(m, 100, start, target) / 3;
    }
    EXPECT_GT(at_one, 0.88) << name;
    EXPECT_LT(at_one, 0.995) << name;
    EXPECT_LT(at_half, at_one - 0.03) << name << ": a reach takes about a second, not less";
    // SVD is exact in task space: ΔX decays as e^(−λt) = e^(−3) ≈ 0.05 at t = 1 s.
    if (std::string(name) == "SVD") {
      EXPECT_NEAR(at_one, 0.95, 0.01);
    }
  }
}

/// A model that records every time t it is asked for, to pin the time convention.
class TimeRecorder final : public SynergyModel {
 public:
  mutable std::vector<double> times;
  std::string name() const override { return "REC"; }
  int parameter_count(int) const override { return 0; }
  void bounds(int, Eigen::VectorXd& lo, Eigen::VectorXd& hi) const override {
    lo.resize(0);
    hi.resize(0);
  }
  std::vector<std::string> parameter_names(int) const override { return {}; }
  Params neutral(int) const override { return Params(0); }
  void apply(double t, const VectorQ&, const VectorQ& dtheta, const Params&, VectorQ& out) const override {
    times.push_back(t);
    out = dtheta;
  }
};

TEST(Controller, TimeIsSecondsSinceTheCurrentSubMovementBegan) {
  const Chain chain = default_arm_chain();
  const VectorQ q0 = start_posture();
  const Eigen::Vector3d start = hand_at(chain, q0);
  Task task{{SubMovement{start + Eigen::Vector3d(0.1, 0, 0.3), -1}, SubMovement{start, 40}}};
  TimeRecorder rec;
  auto ik = make_ik_optimiser("SVD");
  ControllerOptions opt;
  opt.rate_hz = 50.0;
  opt.hold_on_reach = false;
  SynthesisSummary s;
  synthesize_frames(chain, q0, task, *ik, rec, Params(0), opt, 60, &s);
  ASSERT_EQ(rec.times.size(), 59u);  // one update per frame, none after the last frame
  EXPECT_EQ(rec.times[0], 0.0);      // frame 0: t = 0
  EXPECT_DOUBLE_EQ(rec.times[1], 1.0 / 50.0);
  EXPECT_DOUBLE_EQ(rec.times[39], 39.0 / 50.0);
  EXPECT_EQ(rec.times[40], 0.0);  // the switch at frame 40 resets t
  EXPECT_DOUBLE_EQ(rec.times[41], 1.0 / 50.0);
  EXPECT_EQ(s.sub_movements_begun, 2);
}

TEST(Controller, ScoringModeSynthesisesExactlyNFramesAndHoldsOnReach) {
  const Chain chain = default_arm_chain();
  const VectorQ q0 = start_posture();
  const Eigen::Vector3d target = hand_at(chain, q0) + Eigen::Vector3d(0.1, 0.0, 0.2);
  auto ik = make_ik_optimiser("NJT");
  const auto sa = make_synergy_model("SA");
  SynthesisSummary s;
  const Motion m = synthesize_frames(chain, q0, reach(target), *ik, *sa, Params::Ones(1), {}, 300, &s);
  EXPECT_EQ(m.frames(), 300);
  EXPECT_EQ(s.frames, 300);
  EXPECT_EQ(s.stop, StopReason::FramesComplete);
  ASSERT_GT(s.held_from_frame, 0);
  ASSERT_LT(s.held_from_frame, 300);
  // Held: Θ is identical from the hold on (NJT would otherwise chatter around the target).
  for (int f = s.held_from_frame; f < 300; ++f) EXPECT_EQ(m.angles.col(f), m.angles.col(s.held_from_frame));
  EXPECT_LE((m.end_effector(299) - target).norm(), ControllerOptions{}.reach_tolerance);

  // With the hold rule off NJT keeps moving around the target.
  ControllerOptions no_hold;
  no_hold.hold_on_reach = false;
  const Motion c = synthesize_frames(chain, q0, reach(target), *ik, *sa, Params::Ones(1), no_hold, 300, &s);
  EXPECT_EQ(s.held_from_frame, -1);
  EXPECT_NE(c.angles.col(298), c.angles.col(299));
}

TEST(Controller, FreeModeStopsOnReachStallOrFrameLimit) {
  const Chain chain = default_arm_chain();
  const VectorQ q0 = start_posture();
  const auto sa = make_synergy_model("SA");
  auto svd = make_ik_optimiser("SVD");
  SynthesisSummary s;
  const Eigen::Vector3d target = hand_at(chain, q0) + Eigen::Vector3d(0, 0, 0.3);
  Motion m = synthesize(chain, q0, reach(target), *svd, *sa, Params::Ones(1), {}, &s);
  EXPECT_EQ(s.stop, StopReason::Reached);
  EXPECT_EQ(m.frames(), s.frames);
  EXPECT_LE((m.end_effector(m.frames() - 1) - target).norm(), 0.005);
  EXPECT_GT(m.frames(), 50);

  // Out of reach: the arm stretches towards it and stalls (JT settles on the closest posture).
  auto jt = make_ik_optimiser("JT");
  m = synthesize(chain, q0, reach(Eigen::Vector3d(2.0, -0.2, 0.0)), *jt, *sa, Params::Ones(1), {}, &s);
  EXPECT_EQ(s.stop, StopReason::Stalled);
  EXPECT_GT(s.final_error, 1.0);

  ControllerOptions few;
  few.max_frames = 10;
  m = synthesize(chain, q0, reach(target), *svd, *sa, Params::Ones(1), few, &s);
  EXPECT_EQ(s.stop, StopReason::FrameLimit);
  EXPECT_EQ(m.frames(), 11);  // frame 0 plus 10 updates
}

TEST(Controller, SwitchesTargetOnReachAndReturnsToRest) {
  const Chain chain = default_arm_chain();
  const VectorQ q0 = start_posture();
  const Eigen::Vector3d rest = hand_at(chain, q0);
  const Task task{{SubMovement{rest + Eigen::Vector3d(0.15, 0.05, 0.25), -1}, SubMovement{rest, -1}}};
  auto dls = make_ik_optimiser("DLS");
  const auto sa = make_synergy_model("SA");
  SynthesisSummary s;
  const Motion m = synthesize(chain, q0, task, *dls, *sa, Params::Ones(1), {}, &s);
  EXPECT_EQ(s.stop, StopReason::Reached);
  EXPECT_EQ(s.sub_movements_begun, 2);
  EXPECT_LE((m.end_effector(m.frames() - 1) - rest).norm(), 0.005);
}

TEST(Controller, JointLimitsAreClamped) {
  const Chain chain = default_arm_chain();
  const VectorQ q0 = start_posture();
  auto jt = make_ik_optimiser("JT");
  const auto sa = make_synergy_model("SA");
  // A target behind the back pushes shoulder flexion to its lower limit.
  const Task task = reach(Eigen::Vector3d(-0.6, -0.2, -0.2));
  const Motion m = synthesize_frames(chain, q0, task, *jt, *sa, Params::Constant(1, 5.0), {}, 300);
  bool touched = false;
  for (int f = 0; f < m.frames(); ++f)
    for (int k = 0; k < 7; ++k) {
      EXPECT_GE(m.angles(k, f), chain.lower()[k]);
      EXPECT_LE(m.angles(k, f), chain.upper()[k]);
      touched = touched || m.angles(k, f) == chain.lower()[k] || m.angles(k, f) == chain.upper()[k];
    }
  EXPECT_TRUE(touched);
  ControllerOptions free;
  free.clamp_limits = false;
  const Motion u = synthesize_frames(chain, q0, task, *jt, *sa, Params::Constant(1, 5.0), free, 300);
  EXPECT_LT(u.angles.row(2).minCoeff(), chain.lower()[2]);
}

TEST(Controller, NumericalFailureIsAStatusNotAnException) {
  class Broken final : public IkOptimiser {
   public:
    std::string name() const override { return "BROKEN"; }
    bool velocities(const Jacobian& j, const Eigen::Vector3d&, VectorQ& v) override {
      v.setZero(j.cols());
      return false;
    }
  } broken;
  const Chain chain = default_arm_chain();
  const auto sa = make_synergy_model("SA");
  SynthesisSummary s;
  const Motion m = synthesize_frames(chain, start_posture(), reach(Eigen::Vector3d(0.3, -0.2, 0)), broken, *sa,
                                     Params::Ones(1), {}, 50, &s);
  EXPECT_EQ(s.stop, StopReason::NumericalFailure);
  EXPECT_NE(s.message.find("BROKEN"), std::string::npos);
  EXPECT_EQ(m.frames(), 1);
}

TEST(Controller, BadInputsAreRejected) {
  const Chain chain = default_arm_chain();
  auto jt = make_ik_optimiser("JT");
  const auto sa = make_synergy_model("SA");
  const Task task = reach(Eigen::Vector3d(0.3, -0.2, 0));
  EXPECT_THROW(synthesize(chain, VectorQ::Zero(6), task, *jt, *sa, Params::Ones(1)), InputError);
  EXPECT_THROW(synthesize(chain, start_posture(), Task{}, *jt, *sa, Params::Ones(1)), InputError);
  EXPECT_THROW(synthesize(chain, start_posture(), task, *jt, *sa, Params::Ones(2)), InputError);
  ControllerOptions bad;
  bad.rate_hz = 0;
  EXPECT_THROW(synthesize(chain, start_posture(), task, *jt, *sa, Params::Ones(1), bad), InputError);
  EXPECT_EQ(bad.validate(), "rate_hz: 0: must be in (0, 10000]");
  const Task backwards{{SubMovement{}, SubMovement{{0, 0, 0}, 20}, SubMovement{{0, 0, 0}, 10}}};
  EXPECT_NE(backwards.validate().find("must be after"), std::string::npos);
}

TEST(Controller, ScoreAgainstEqualsTheDistanceOfTheSynthesisedMotion) {
  const Chain chain = default_arm_chain();
  const VectorQ q0 = start_posture();
  const Eigen::Vector3d target = hand_at(chain, q0) + Eigen::Vector3d(0.2, 0.05, 0.25);
  auto jt = make_ik_optimiser("JT");
  const auto sc = make_synergy_model("SC");
  Params truth(9);
  truth << 1.5, 0.5, 2.0, 1.0, 0.7, 1.2, 0.3, 3.0, 8.0;
  const Motion captured = synthesize_frames(chain, q0, reach(target), *jt, *sc, truth, {}, 150);
  Controller controller(chain);
  EXPECT_EQ(score_against(controller, captured, q0, reach(target), *jt, *sc, truth, {}), 0.0);
  const Params other = sc->neutral(7);
  const double d = score_against(controller, captured, q0, reach(target), *jt, *sc, other, {});
  const Motion synthesised = synthesize_frames(chain, q0, reach(target), *jt, *sc, other, {}, 150);
  EXPECT_GT(d, 0.001);
  EXPECT_NEAR(d, distance(captured, synthesised), 1e-15);
}

TEST(MinimumJerk, PositionAndBellEqualTheClosedForms) {
  for (double tau = -0.5; tau <= 1.5; tau += 0.03125) {
    const double c = std::clamp(tau, 0.0, 1.0);
    EXPECT_NEAR(min_jerk_position(tau), 10 * std::pow(c, 3) - 15 * std::pow(c, 4) + 6 * std::pow(c, 5), 1e-15) << tau;
    // The bell is the position's derivative, normalised to a peak of 1: (30τ²(1−τ)²)/1.875.
    const double bell = tau >= 0 && tau < 1 ? 30 * tau * tau * (1 - tau) * (1 - tau) / 1.875 : 0.0;
    EXPECT_NEAR(min_jerk_bell(tau), bell, 1e-15) << tau;
  }
  EXPECT_EQ(min_jerk_bell(0.5), 1.0);
  EXPECT_EQ(min_jerk_position(1.0), 1.0);
  // A finite difference of the position is the bell × 1.875.
  const double h = 1e-6;
  for (const double tau : {0.1, 0.3, 0.5, 0.77})
    EXPECT_NEAR((min_jerk_position(tau + h) - min_jerk_position(tau - h)) / (2 * h), 1.875 * min_jerk_bell(tau), 1e-8);
}

TEST(MinimumJerk, TheTargetShapingModelSteersAlongTheMinimumJerkPath) {
  const Chain chain = default_arm_chain();
  const VectorQ q0 = start_posture();
  const Eigen::Vector3d start = hand_at(chain, q0);
  const Eigen::Vector3d target = start + Eigen::Vector3d(0.2, 0.05, 0.25);
  const auto mj = make_synergy_model("MJ");
  ASSERT_TRUE(mj->shapes_target());
  EXPECT_EQ(mj->parameter_names(7), (std::vector<std::string>{"g", "T"}));
  Params p(2);
  p << 1.0, 0.8;
  // The shaped target is the closed form from the hand's start.
  for (const double t : {0.0, 0.2, 0.4, 0.8, 1.2}) {
    const Eigen::Vector3d x = mj->shaped_target(t, start, target, p);
    EXPECT_LT((x - (start + (target - start) * min_jerk_position(t / 0.8))).norm(), 1e-15) << t;
  }
  // At t = 0 the shaped target is the hand itself: the first update is zero.
  IkOptions stiff;
  stiff.svd_gain = 60.0;  // a stiff tracker, so the hand follows x*(t) closely
  auto svd = make_ik_optimiser("SVD", stiff);
  const Motion m = synthesize_frames(chain, q0, reach(target), *svd, *mj, p, {}, 150);
  EXPECT_EQ(m.angles.col(1), m.angles.col(0));
  double worst = 0;
  for (int f = 10; f < 150; ++f) {
    const Eigen::Vector3d x = start + (target - start) * min_jerk_position(f * 0.01 / 0.8);
    worst = std::max(worst, (m.end_effector(f) - x).norm());
  }
  EXPECT_LT(worst, 0.02) << "the hand should track the minimum-jerk path (a step reach is ~15 cm off)";
  // Its speed is a bell peaking near T/2.
  const SpeedPeak peak = speed_peak(end_effector_speed(m), 100);
  EXPECT_NEAR(peak.time_s, 0.4, 0.05);
  // phiMJ: the bell as a time function; after t = T the update is zero, so the posture stays.
  const auto mb_mj = make_synergy_model("MB-phiMJ");
  EXPECT_EQ(mb_mj->parameter_count(7), 8);
  EXPECT_EQ(mb_mj->parameter_names(7).back(), "T");
  Params q = mb_mj->neutral(7);
  q.head(7).setConstant(2.0);
  q[7] = 0.6;
  auto jt = make_ik_optimiser("JT");
  const Motion b = synthesize_frames(chain, q0, reach(target), *jt, *mb_mj, q, {}, 120);
  EXPECT_EQ(b.angles.col(1), b.angles.col(0));    // φ(0) = 0
  EXPECT_EQ(b.angles.col(119), b.angles.col(61)); // φ = 0 from t = 0.6 s
  EXPECT_NE(b.angles.col(30), b.angles.col(0));
}

}  // namespace
}  // namespace synergy
