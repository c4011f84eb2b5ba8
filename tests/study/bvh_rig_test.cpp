// The rotation-rig BVH (io/bvh_writer.hpp, write_rig_bvh) read back by an independent reader
// written here from the BVH format's own semantics: a joint's OFFSET, then its CHANNELS consumed
// in order from each MOTION line; position channels add to the offset; rotation channels, in
// degrees, multiply in the order listed (intrinsic); a joint's rotation turns its children.
// Hand cases against forward kinematics, real HuG-MP and HDM05 runs against the archive's
// positions (synthesised: the stored angles; captured: tracked on the run's rig), and assimp.
#include <array>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <map>
#include <memory>
#include <numbers>
#include <regex>
#include <sstream>
#include <string>
#include <unistd.h>
#include <vector>

#include <Eigen/Geometry>
#include <gtest/gtest.h>

#include <synergy/core/kinematics.hpp>
#include <synergy/archive/archive.hpp>
#include <synergy/io/bvh_writer.hpp>
#include <synergy/prep/retarget.hpp>
#include <synergy/study/fit.hpp>
#include "test_support.hpp"

namespace synergy {
namespace {

namespace fs = std::filesystem;

/// The independent reader: joints in declaration order with their parents, offsets and channels.
struct BvhFile {
  struct Node {
    std::string name;  ///< "End Site" nodes are named PARENT/end
    int parent = -1;
    Eigen::Vector3d offset = Eigen::Vector3d::Zero();
    std::vector<std::string> channels;
  };
  std::vector<Node> nodes;
  int frames = 0;
  double frame_time = 0.0;
  std::vector<std::vector<double>> values;  ///< per frame

  int find(const std::string& name) const {
    for (std::size_t i = 0; i < nodes.size(); ++i)
      if (nodes[i].name == name) return static_cast<int>(i);
    return -1;
  }

  /// World positions of every node at a frame, in the file's axes and units.
  std::vector<Eigen::Vector3d> positions(int frame) const {
    std::vector<Eigen::Vector3d> pos(nodes.size());
    std::vector<Eigen::Matrix3d> rot(nodes.size());
    std::size_t v = 0;
    const std::vector<double>& row = values[static_cast<std::size_t>(frame)];
    for (std::size_t i = 0; i < nodes.size(); ++i) {
      const Node& n = nodes[i];
      Eigen::Vector3d t = n.offset;
      Eigen::Matrix3d r = Eigen::Matrix3d::Identity();
      for (const std::string& c : n.channels) {
        const double x = row.at(v++);
        const int axis = c[0] == 'X' ? 0 : c[0] == 'Y' ? 1 : 2;
        if (c.find("position") != std::string::npos) t[axis] += x;
        else r = r * Eigen::AngleAxisd(x * std::numbers::pi / 180.0, Eigen::Vector3d::Unit(axis)).toRotationMatrix();
      }
      if (n.parent < 0) {
        pos[i] = t;
        rot[i] = r;
      } else {
        const auto p = static_cast<std::size_t>(n.parent);
        pos[i] = pos[p] + rot[p] * t;
        rot[i] = rot[p] * r;
      }
    }
    EXPECT_EQ(v, row.size()) << "channels and values disagree";
    return pos;
  }
};

BvhFile parse_bvh(const std::string& text) {
  std::istringstream in(text);
  BvhFile f;
  std::vector<int> stack;
  std::string w;
  int pending = -1;
  while (in >> w) {
    if (w == "HIERARCHY") continue;
    if (w == "ROOT" || w == "JOINT" || w == "End") {
      BvhFile::Node n;
      if (w == "End") {
        in >> w;  // "Site"
        n.name = f.nodes[static_cast<std::size_t>(stack.back())].name + "/end";
      } else {
        in >> n.name;
      }
      n.parent = stack.empty() ? -1 : stack.back();
      f.nodes.push_back(n);
      pending = static_cast<int>(f.nodes.size()) - 1;
    } else if (w == "{") {
      stack.push_back(pending);
    } else if (w == "}") {
      stack.pop_back();
    } else if (w == "OFFSET") {
      Eigen::Vector3d& o = f.nodes[static_cast<std::size_t>(stack.back())].offset;
      in >> o.x() >> o.y() >> o.z();
    } else if (w == "CHANNELS") {
      int n = 0;
      in >> n;
      for (int i = 0; i < n; ++i) {
        in >> w;
        f.nodes[static_cast<std::size_t>(stack.back())].channels.push_back(w);
      }
    } else if (w == "MOTION") {
      in >> w >> f.frames >> w >> w >> f.frame_time;  // Frames: N  Frame Time: t
      std::size_t count = 0;
      for (const auto& n : f.nodes) count += n.channels.size();
      for (int k = 0; k < f.frames; ++k) {
        std::vector<double> row(count);
        for (double& x : row) in >> x;
        f.values.push_back(row);
      }
      EXPECT_TRUE(in.good() || in.eof());
      break;
    }
  }
  return f;
}

/// Trunk-frame metres from the file's axes and units.
Eigen::Vector3d to_trunk(const Eigen::Vector3d& v, io::BvhUp up, double metres_per_unit) {
  const Eigen::Vector3d t = up == io::BvhUp::Y ? Eigen::Vector3d(v.z(), v.x(), v.y()) : v;
  return t * metres_per_unit;
}

std::string write(const Chain& chain, const io::RigFrames& frames, const io::BvhRigOptions& o) {
  std::ostringstream out;
  io::write_rig_bvh(out, chain, frames, o);
  return out.str();
}

/// Largest distance between the chain's FK points (and end effector) at each frame's angles, plus
/// the root, and the reader's joints and end site.
double largest_error(const Chain& chain, const io::RigFrames& frames, const io::BvhRigOptions& o) {
  const BvhFile f = parse_bvh(write(chain, frames, o));
  EXPECT_EQ(f.frames, frames.angles.cols());
  EXPECT_NEAR(f.frame_time, 1.0 / frames.rate_hz, 1e-15);
  KinematicsWorkspace ws(chain);
  double worst = 0.0;
  for (int k = 0; k < f.frames; ++k) {
    forward_kinematics(chain, ws, frames.angles.col(k));
    const std::vector<Eigen::Vector3d> pos = f.positions(k);
    for (int p = 0; p < chain.num_points(); ++p) {
      const std::string name = p < chain.num_joints() ? chain.joint(p).name : chain.joint(p - 1).name + "/end";
      const int i = f.find(name);
      EXPECT_GE(i, 0) << name;
      if (i < 0) return 1e9;
      const Eigen::Vector3d expect = ws.point(p) + frames.root.col(k);
      worst = std::max(worst, (to_trunk(pos[static_cast<std::size_t>(i)], o.up, o.metres_per_unit) - expect).norm());
    }
  }
  return worst;
}

io::RigFrames random_frames(const Chain& chain, int count, unsigned seed) {
  std::srand(seed);
  const auto u = [] { return static_cast<double>(std::rand()) / RAND_MAX; };
  io::RigFrames fr;
  fr.name = "random";
  fr.rate_hz = 120.0;
  fr.angles.resize(chain.num_dofs(), count);
  fr.root.resize(3, count);
  for (int k = 0; k < count; ++k) {
    for (int d = 0; d < chain.num_dofs(); ++d)
      fr.angles(d, k) = chain.lower()[d] + u() * (chain.upper()[d] - chain.lower()[d]);
    fr.root.col(k) = Eigen::Vector3d(u() - 0.5, u() - 0.5, u() - 0.5) * 0.1;
  }
  return fr;
}

TEST(BvhRig, TheDefaultArmReadsBackToItsForwardKinematicsInBothUpAxesAndUnits) {
  const Chain chain = default_arm_chain();
  const io::RigFrames fr = random_frames(chain, 40, 3);
  EXPECT_LT(largest_error(chain, fr, {}), 1e-12);
  EXPECT_LT(largest_error(chain, fr, {0.01, io::BvhUp::Y}), 1e-12);
  EXPECT_LT(largest_error(chain, fr, {0.001, io::BvhUp::Z}), 1e-12);
  // Every joint but the root writes rotation channels only, one per DoF on the default arm.
  const BvhFile f = parse_bvh(write(chain, fr, {}));
  ASSERT_EQ(f.nodes.size(), static_cast<std::size_t>(chain.num_joints() + 2));
  for (std::size_t i = 1; i + 1 < f.nodes.size(); ++i)
    for (const std::string& c : f.nodes[i].channels) EXPECT_NE(c.find("rotation"), std::string::npos) << c;
  EXPECT_EQ(f.nodes[0].channels.size(), 6u);
  // The shoulder's channels are its DoFs' axes in the file (Y up): flexion −y → X, abduction −x → Z,
  // rotation z → Y, with the angles' signs.
  const BvhFile::Node& shoulder = f.nodes[static_cast<std::size_t>(f.find("shoulder"))];
  EXPECT_EQ(shoulder.channels, (std::vector<std::string>{"Xrotation", "Zrotation", "Yrotation"}));
}

TEST(BvhRig, JointsWithObliqueOrRepeatedAxesWriteEulerAnglesThatReadBack) {
  std::vector<Joint> joints;
  joints.push_back({"base", Role::Clavicle, Eigen::Vector3d(0.01, 0.02, 0.03),
                    {Dof{"a", Eigen::Vector3d(1, 1, 0).normalized(), -3, 3},
                     Dof{"b", Eigen::Vector3d(0, 0.3, 0.9).normalized(), -3, 3}}});
  joints.push_back({"upper", Role::Shoulder, Eigen::Vector3d(0, -0.2, 0),
                    {Dof{"x1", Eigen::Vector3d::UnitX(), -3, 3}, Dof{"x2", Eigen::Vector3d::UnitX(), -3, 3},
                     Dof{"z", Eigen::Vector3d::UnitZ(), -3, 3}}});
  joints.push_back({"lower", Role::Elbow, Eigen::Vector3d(0.05, 0, -0.3),
                    {Dof{"f", Eigen::Vector3d(0.2, -1, 0.1).normalized(), -3, 3}}});
  const Chain chain("oblique", joints, Eigen::Vector3d(0.02, 0.01, -0.25));
  const io::RigFrames fr = random_frames(chain, 60, 5);
  EXPECT_LT(largest_error(chain, fr, {}), 1e-9);
  EXPECT_LT(largest_error(chain, fr, {0.01, io::BvhUp::Z}), 1e-9);
  const BvhFile f = parse_bvh(write(chain, fr, {}));
  EXPECT_EQ(f.nodes[static_cast<std::size_t>(f.find("upper"))].channels,
            (std::vector<std::string>{"Zrotation", "Xrotation", "Yrotation"}));
  // Gimbal lock (the middle Euler angle at ±90°) still reads back.
  io::RigFrames lock = fr;
  lock.angles.setZero();
  lock.angles(2, 0) = std::numbers::pi / 2;  // upper.x1: X by 90° in the trunk frame
  lock.angles(4, 0) = 0.7;
  EXPECT_LT(largest_error(chain, lock, {0.01, io::BvhUp::Z}), 1e-9);
}

TEST(BvhRig, BadFramesAreRefusedWithTheirProblem) {
  const Chain chain = default_arm_chain();
  io::RigFrames fr = random_frames(chain, 3, 1);
  fr.angles(0, 1) = std::nan("");
  std::ostringstream out;
  EXPECT_THROW(io::write_rig_bvh(out, chain, fr), io::IoError);
  fr = random_frames(chain, 3, 1);
  fr.root.resize(3, 2);
  try {
    io::write_rig_bvh(out, chain, fr);
    ADD_FAILURE() << "no error";
  } catch (const io::IoError& e) {
    EXPECT_NE(std::string(e.what()).find("2 root positions for 3 frames"), std::string::npos) << e.what();
  }
  EXPECT_THROW(io::write_rig_bvh(out, chain, random_frames(chain, 3, 1), {0.0, io::BvhUp::Y}), io::IoError);
  EXPECT_EQ(io::parse_bvh_up("z"), io::BvhUp::Z);
  EXPECT_FALSE(io::parse_bvh_up("x"));
}

fs::path fresh(const std::string& name) {
  const fs::path dir = fs::path(::testing::TempDir()) / (name + "_" + std::to_string(::getpid()));
  fs::remove_all(dir);
  fs::create_directories(dir);
  return dir;
}

struct RealCase {
  const char* label;
  const char* relative;  ///< under ../shared/mocap
  const char* subject;   ///< HuG-MP selection, or empty
  double captured_mean_rms;  ///< bounds on the captured export's tracking residual (m)
  double captured_max;
};

class BvhRigReal : public ::testing::TestWithParam<RealCase> {};

// A short real fit archived, then both exports of its run read back by the independent reader:
// the synthesised one must put every joint where the archive's positions are (1 mm; in fact to
// rounding), the captured one within its tracking residual of the captured positions.
TEST_P(BvhRigReal, ExportsReadBackToTheArchivesPositions) {
  const RealCase c = GetParam();
  SYNERGY_REQUIRE_MOCAP(c.relative);
  const fs::path dir = fresh(std::string("bvh_rig_") + c.label);
  study::FitRequest req;
  req.motions = {(testing::mocap_dir() / c.relative).string()};
  if (*c.subject) req.select.subjects = {c.subject};
  req.select.limit = 1;
  req.model = "SC";
  req.budget = 300;
  req.archive = (dir / "a.h5").string();
  study::SweepOptions so;
  so.threads = 1;
  const study::FitOutcome out = study::run_fit(req, so);
  const archive::ArchiveReader reader(out.archive);
  const archive::RunRecord run = reader.run(out.record.run_id);
  ASSERT_FALSE(run.syntheses.empty());
  const archive::SynthesisRecord& s = run.syntheses.front();
  const Chain chain = archive::rebuild_chain(s.chain);
  const Motion& syn = s.motion;
  ASSERT_EQ(syn.angles.cols(), syn.frames());

  for (const io::BvhRigOptions o : {io::BvhRigOptions{}, io::BvhRigOptions{0.01, io::BvhUp::Z}}) {
    io::RigFrames fr{syn.name, syn.rate_hz, Eigen::Matrix3Xd::Zero(3, syn.frames()), syn.angles};
    const BvhFile f = parse_bvh(write(chain, fr, o));
    double worst = 0.0;
    for (int k = 0; k < syn.frames(); ++k) {
      const std::vector<Eigen::Vector3d> pos = f.positions(k);
      for (int p = 0; p < syn.points(); ++p) {
        const int j = [&] {
          for (int q = 0; q < chain.num_points(); ++q)
            if (chain.point_role(q) == syn.roles[static_cast<std::size_t>(p)])
              return q < chain.num_joints() ? f.find(chain.joint(q).name) : f.find(chain.joint(q - 1).name + "/end");
          return -1;
        }();
        ASSERT_GE(j, 0);
        worst = std::max(worst, (to_trunk(pos[static_cast<std::size_t>(j)], o.up, o.metres_per_unit) - syn.point(k, p)).norm());
      }
    }
    EXPECT_LT(worst, 1e-3) << c.label;
    EXPECT_LT(worst, 1e-9) << c.label << ": the rig should reproduce the stored positions to rounding";
  }

  // The captured motion tracked on the same rig.
  const Motion captured = reader.motion(s.motion_id).motion;
  const prep::TrackResult track = prep::track_motion(chain, captured, s.theta0);
  EXPECT_LT(track.mean_rms, c.captured_mean_rms) << c.label;
  EXPECT_LT(track.max_residual, c.captured_max) << c.label;
  const io::RigFrames fr{captured.name, captured.rate_hz, track.root, track.angles};
  const BvhFile f = parse_bvh(write(chain, fr, {}));
  double worst = 0.0;
  for (int k = 0; k < captured.frames(); ++k) {
    const std::vector<Eigen::Vector3d> pos = f.positions(k);
    for (int p = 0; p < captured.points(); ++p) {
      int j = -1;
      for (int q = 0; q < chain.num_points(); ++q)
        if (chain.point_role(q) == captured.roles[static_cast<std::size_t>(p)])
          j = q < chain.num_joints() ? f.find(chain.joint(q).name) : f.find(chain.joint(q - 1).name + "/end");
      ASSERT_GE(j, 0);
      worst = std::max(worst, (to_trunk(pos[static_cast<std::size_t>(j)], io::BvhUp::Y, 1.0) - captured.point(k, p)).norm());
    }
  }
  // What the reader sees is what the tracking reported: the file adds no error of its own.
  EXPECT_NEAR(worst, track.max_residual, 1e-9) << c.label;
  std::printf("[ %s ] captured on the rig: mean RMS %.3f mm, largest %.3f mm over %d frames\n", c.label,
              track.mean_rms * 1e3, track.max_residual * 1e3, captured.frames());

  // assimp reads the synthesised rig with rotation keys that are not all identity.
  const std::string path = (dir / "rig.bvh").string();
  io::write_rig_bvh(path, chain, io::RigFrames{syn.name, syn.rate_hz, Eigen::Matrix3Xd::Zero(3, syn.frames()), syn.angles});
  const std::string xml = (dir / "rig.assxml").string();
  const std::string cmd = "assimp dump '" + path + "' '" + xml + "' >/dev/null 2>&1";
  ASSERT_EQ(std::system(cmd.c_str()), 0) << "assimp dump failed (is assimp-utils installed?)";
  std::ifstream in(xml);
  const std::string dump((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  for (const char* joint : {"shoulder", "elbow"}) {
    const std::size_t at = dump.find(std::string("<NodeAnim node=\"") + joint + "\">");
    ASSERT_NE(at, std::string::npos) << joint;
    const std::size_t keys = dump.find("<RotationKeyList", at);
    const std::size_t end = dump.find("</RotationKeyList>", keys);
    ASSERT_NE(keys, std::string::npos);
    const std::string list = dump.substr(keys, end - keys);
    std::regex quat(R"(<RotationKey time="[^"]*">\s*(\S+)\s+(\S+)\s+(\S+)\s+(\S+))");
    double largest = 0.0;
    int count = 0;
    for (auto it = std::sregex_iterator(list.begin(), list.end(), quat); it != std::sregex_iterator(); ++it, ++count)
      for (int i = 1; i <= 3; ++i) largest = std::max(largest, std::abs(std::stod((*it)[i].str())));
    EXPECT_EQ(count, syn.frames()) << joint;
    EXPECT_GT(largest, 0.01) << joint << ": assimp sees no rotation";
  }
}

INSTANTIATE_TEST_SUITE_P(RealData, BvhRigReal,
                         ::testing::Values(RealCase{"hugmp", "hug_mp/csv/S01_trajs.csv", "S01", 0.001, 0.002},
                                           RealCase{"hdm05", "hdm05_grabHighR/amc/HDM_bd_grabHighR_001_120.amc", "",
                                                    0.01, 0.03}),
                         [](const auto& param_info) { return std::string(param_info.param.label); });

}  // namespace
}  // namespace synergy
