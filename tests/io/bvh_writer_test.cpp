#include <synergy/io/bvh_writer.hpp>

#include <array>
#include <cstdio>
#include <filesystem>
#include <memory>
#include <regex>
#include <unistd.h>

#include <gtest/gtest.h>

#include <sstream>
#include <synergy/core/controller.hpp>
#include <synergy/io/bvh.hpp>
#include <synergy/io/load_motion.hpp>
#include "io_test_support.hpp"

namespace synergy::io {
namespace {

/// Reads back the positions of a written motion's joints, in storage order.
Motion read_back(const std::string& path, const Motion& like, double metres_per_unit) {
  BvhOptions o;
  o.metres_per_unit = metres_per_unit;
  o.unwrap = false;
  const Capture c = read_bvh(path, o);
  Motion out;
  out.rate_hz = c.motion.rate_hz;
  out.resize(c.motion.frames(), like.roles);
  SkeletonPose pose;
  for (int f = 0; f < c.motion.frames(); ++f) {
    const auto col = c.motion.values.col(f);
    evaluate_pose(c.skeleton, std::span<const double>(col.data(), static_cast<std::size_t>(col.size())), pose);
    for (int p = 0; p < like.points(); ++p) {
      const int j = c.skeleton.find(bvh_joint_name(like.roles[static_cast<std::size_t>(p)]));
      EXPECT_GE(j, 0);
      const Eigen::Vector3d& w = pose.position[static_cast<std::size_t>(j)];
      out.point(f, p) = Eigen::Vector3d(w.z(), w.x(), w.y());  // the file is Y up (trunk z)
    }
  }
  return out;
}

std::string temp_path(const std::string& name) {
  return (std::filesystem::temp_directory_path() / ("synergy_io_" + std::to_string(::getpid()) + "_" + name)).string();
}

Motion synthetic_motion() {
  // Points on a deterministic curve, 4 roles (no clavicle), 7 frames at 50 Hz.
  Motion m;
  m.name = "synthetic";
  m.rate_hz = 50.0;
  m.resize(7, {Role::Shoulder, Role::Elbow, Role::Wrist, Role::EndEffector});
  for (int f = 0; f < 7; ++f)
    for (int p = 0; p < 4; ++p)
      m.point(f, p) = Eigen::Vector3d(0.1 * p + 0.013 * f, -0.2 - 0.0071 * p * f, -0.3 * p + 1e-7 * f * f);
  return m;
}

TEST(BvhWriter, RoundTripsPositionsOfASynthesisedMotion) {
  const Motion m = synthetic_motion();
  for (const double unit : {1.0, 0.01}) {
    const std::string path = temp_path("synth.bvh");
    write_motion_bvh(path, m, BvhWriteOptions{unit});
    const Motion back = read_back(path, m, unit);
    ASSERT_EQ(back.frames(), m.frames());
    EXPECT_NEAR(back.rate_hz, 50.0, 1e-9);
    EXPECT_LT((back.positions - m.positions).cwiseAbs().maxCoeff(), 1e-9) << unit;
    std::filesystem::remove(path);
  }
}

TEST(BvhWriter, RoundTripsACapturedMotionEveryFrame) {
  SYNERGY_REQUIRE_MOCAP("hdm05_grabHighR");
  const Motion m = load_any_motion(testing::hdm05_dir() + "/amc/HDM_mm_grabHighR_018_120.amc").at(0);
  const std::string path = temp_path("hdm.bvh");
  write_motion_bvh(path, m);
  const Motion back = read_back(path, m, 1.0);
  ASSERT_EQ(back.frames(), 460);
  EXPECT_LT((back.positions - m.positions).cwiseAbs().maxCoeff(), 1e-9);
  std::filesystem::remove(path);
}

TEST(BvhWriter, RejectsInvalidOptionsAndMotions) {
  EXPECT_EQ(BvhWriteOptions{}.validate(), "");
  EXPECT_NE(BvhWriteOptions{0.0}.validate(), "");
  std::ostringstream out;
  EXPECT_THROW(write_motion_bvh(out, Motion{}), IoError);
}

// assimp (Debian assimp-utils) must be installed: scripts/setup-debian.sh installs it. Never skipped.
TEST(BvhWriter, AssimpReadsTheFileWithTheRightNodeCount) {
  const Motion m = synthetic_motion();
  const std::string path = temp_path("assimp.bvh");
  write_motion_bvh(path, m, BvhWriteOptions{0.01});
  const std::string cmd = "assimp info '" + path + "' 2>&1";
  std::unique_ptr<FILE, int (*)(FILE*)> pipe(::popen(cmd.c_str(), "r"), ::pclose);
  ASSERT_TRUE(pipe) << "cannot run: " << cmd;
  std::string output;
  std::array<char, 4096> buf{};
  while (std::fgets(buf.data(), static_cast<int>(buf.size()), pipe.get())) output += buf.data();
  const int status = ::pclose(pipe.release());
  std::filesystem::remove(path);
  ASSERT_EQ(status, 0) << "assimp info failed (is assimp-utils installed?):\n" << output;
  std::smatch match;
  ASSERT_TRUE(std::regex_search(output, match, std::regex("Nodes:\\s+(\\d+)"))) << output;
  // trunk + one joint per point + the end site.
  EXPECT_EQ(std::stoi(match[1].str()), m.points() + 2) << output;
  ASSERT_TRUE(std::regex_search(output, match, std::regex("Animation Channels:\\s+(\\d+)"))) << output;
  EXPECT_EQ(std::stoi(match[1].str()), m.points() + 1) << output;
}

}  // namespace
}  // namespace synergy::io

namespace synergy::io {
namespace {

TEST(BvhWriter, AnExportedSynthesisReadsBackIntoTheTrunkFrameByRoleNames) {
  const Chain chain = default_arm_chain();
  VectorQ q0(7);
  q0 << 0, 0, 0.17, 0.17, 0, 1.4, 0;  // clavicle at zero in the first frame: the rest pose is square
  auto ik = make_ik_optimiser("JT");
  const auto sc = make_synergy_model("SC");
  const Task task{{SubMovement{Eigen::Vector3d(0.4, -0.1, 0.05), -1}}};
  const Motion m = synthesize_frames(chain, q0, task, *ik, *sc, sc->neutral(7), {}, 80);
  const std::string path = temp_path("synergy_export.bvh");
  write_motion_bvh(path, m);
  const std::vector<Motion> back = load_any_motion(path);
  ASSERT_EQ(back.size(), 1u);
  ASSERT_EQ(back[0].roles, m.roles);
  ASSERT_EQ(back[0].frames(), 80);
  EXPECT_LT((back[0].positions - m.positions).cwiseAbs().maxCoeff(), 1e-9);
  std::filesystem::remove(path);
}

}  // namespace
}  // namespace synergy::io
