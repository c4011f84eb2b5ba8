// HuG-MP reader: the exoskeleton chain's signs, parsing, rejection of malformed input, selection,
// reach+return concatenation, its format's options, and the shared real files (skipped without
// ../shared/mocap).
#include <synergy/io/hugmp.hpp>

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <map>
#include <numbers>

#include <gtest/gtest.h>
#include <unistd.h>

#include <synergy/core/kinematics.hpp>
#include <synergy/io/load_motion.hpp>
#include <synergy/io/text_file.hpp>
#include <synergy/core/errors.hpp>
#include "tests/test_support.hpp"

namespace synergy::io {
namespace {

constexpr double kDeg = std::numbers::pi / 180.0;
const char* kHeader =
    "task,repetition,motion_id,from,to,sample,q1_sh_abd_add_deg,q2_sh_flex_ext_deg,q3_sh_int_ext_rot_deg,"
    "q4_elbow_flex_ext_deg\n";

Eigen::Vector3d hand(const Chain& c, double q1, double q2, double q3, double q4) {
  KinematicsWorkspace ws(c);
  VectorQ q(4);
  q << q1 * kDeg, q2 * kDeg, q3 * kDeg, q4 * kDeg;
  forward_kinematics(c, ws, q);
  return ws.end_effector;
}

TEST(HugmpChain, ZeroHangsDownAndSignsFollowTheDataset) {
  HugmpArm arm;
  const Chain c = hugmp_chain(arm);
  EXPECT_EQ(c.num_dofs(), 4);
  EXPECT_EQ(c.num_points(), 3);
  EXPECT_EQ(c.point_role(0), Role::Shoulder);
  EXPECT_EQ(c.point_role(1), Role::Elbow);
  EXPECT_EQ(c.point_role(2), Role::EndEffector);
  const double L = arm.upper_arm + arm.forearm_hand;
  EXPECT_TRUE(hand(c, 0, 0, 0, 0).isApprox(Eigen::Vector3d(0, 0, -L), 1e-12));
  // q2 negative: forward flexion.
  EXPECT_TRUE(hand(c, 0, -90, 0, 0).isApprox(Eigen::Vector3d(L, 0, 0), 1e-12));
  // q1 negative: the right arm abducts to −y.
  EXPECT_TRUE(hand(c, -90, 0, 0, 0).isApprox(Eigen::Vector3d(0, -L, 0), 1e-12));
  // q4 positive: elbow flexion brings the forearm forward.
  EXPECT_TRUE(hand(c, 0, 0, 0, 90).isApprox(Eigen::Vector3d(arm.forearm_hand, 0, -arm.upper_arm), 1e-12));
  // q3 positive with the elbow at 90°: external rotation swings the forearm outwards (−y).
  EXPECT_TRUE(hand(c, 0, 0, 90, 90).isApprox(Eigen::Vector3d(0, -arm.forearm_hand, -arm.upper_arm), 1e-12));
}

TEST(HugmpChain, LengthsAndShoulderAreSettableAndValidated) {
  HugmpArm arm;
  arm.upper_arm = 0.25;
  arm.forearm_hand = 0.40;
  arm.shoulder = Eigen::Vector3d(0, -0.17, 0);
  const Chain c = hugmp_chain(arm);
  EXPECT_TRUE(hand(c, 0, 0, 0, 0).isApprox(Eigen::Vector3d(0, -0.17, -0.65), 1e-12));
  arm.upper_arm = -1;
  EXPECT_NE(arm.validate().find("upper_arm"), std::string::npos);
  EXPECT_THROW(hugmp_chain(arm), ChainError);
}

std::string two_motions() {
  std::string s = kHeader;
  s += "4,2,19,R,1,0,-17,-7,-11,33\n4,2,19,R,1,1,-20,-30,-10,40\n4,2,19,R,1,2,-41,-78,-6,54\n";
  s += "4,2,20,1,R,0,-41,-78,-6,54\n4,2,20,1,R,1,-30,-40,-8,45\n4,2,20,1,R,2,-17,-7,-11,33\n";
  return s;
}

TEST(HugmpCsv, ParsesMotionsWithTagsAnglesAndPositions) {
  const auto ms = parse_hugmp_csv(two_motions(), "dir/S03_trajs.csv");
  ASSERT_EQ(ms.size(), 2u);
  const Motion& m = ms[0];
  EXPECT_EQ(m.name, "S03_t4_r02_m19");
  EXPECT_EQ(m.frames(), 3);
  EXPECT_DOUBLE_EQ(m.rate_hz, 100.0);
  EXPECT_TRUE(m.validate().empty()) << m.validate();
  EXPECT_EQ(m.roles, (std::vector<Role>{Role::Shoulder, Role::Elbow, Role::EndEffector}));
  EXPECT_EQ(m.tags.at("subject"), "S03");
  EXPECT_EQ(m.tags.at("task"), "4");
  EXPECT_EQ(m.tags.at("repetition"), "2");
  EXPECT_EQ(m.tags.at("motion_id"), "19");
  EXPECT_EQ(m.tags.at("from"), "R");
  EXPECT_EQ(m.tags.at("to"), "1");
  EXPECT_EQ(m.tags.at("kind"), "reach");
  EXPECT_EQ(ms[1].tags.at("kind"), "return");
  ASSERT_EQ(m.angles.rows(), 4);
  EXPECT_NEAR(m.angles(1, 2), -78 * kDeg, 1e-15);
  EXPECT_EQ(m.dof_names[3], "q4_elbow_flex_ext");
  const Chain c = hugmp_chain();
  EXPECT_TRUE(m.end_effector(2).isApprox(hand(c, -41, -78, -6, 54), 1e-12));
  EXPECT_TRUE(m.point(1, 0).isZero());
  EXPECT_NEAR((m.point(1, 1) - m.point(1, 0)).norm(), 0.30, 1e-12);
  EXPECT_NEAR((m.point(1, 2) - m.point(1, 1)).norm(), 0.35, 1e-12);
}

TEST(HugmpCsv, TableGivesKindsAndMustAgree) {
  const auto table = parse_hugmp_motions(
      "motion_id,task,motion_in_task,from,to,kind\n19,4,1,R,1,reach\n20,4,2,1,R,return\n", "motions.csv");
  ASSERT_EQ(table.size(), 2u);
  EXPECT_EQ(find_motion_info(table, 20)->kind, "return");
  EXPECT_EQ(find_motion_info(table, 21), nullptr);
  HugmpOptions o;
  o.table = table;
  EXPECT_EQ(parse_hugmp_csv(two_motions(), "S01_trajs.csv", o).size(), 2u);
  o.table[1].to = "K";
  try {
    parse_hugmp_csv(two_motions(), "S01_trajs.csv", o);
    FAIL() << "expected IoError";
  } catch (const IoError& e) {
    EXPECT_NE(std::string(e.what()).find("S01_trajs.csv:5: motion_id 20"), std::string::npos) << e.what();
  }
  o.table.pop_back();
  EXPECT_THROW(parse_hugmp_csv(two_motions(), "S01_trajs.csv", o), IoError);
  EXPECT_THROW(parse_hugmp_motions("motion_id,task\n", "m.csv"), IoError);
  EXPECT_THROW(parse_hugmp_motions("motion_id,task,motion_in_task,from,to,kind\n1,1,1,X,1,reach\n", "m.csv"), IoError);
}

/// Replaces line `line` (1-based) of two_motions() and expects IoError "f.csv:<line>: …<what>…".
void expect_rejected(int line, const std::string& replacement, const std::string& what) {
  std::string s = two_motions();
  std::size_t pos = 0;
  for (int l = 1; l < line; ++l) pos = s.find('\n', pos) + 1;
  const std::size_t end = s.find('\n', pos);
  s.replace(pos, end - pos, replacement);
  try {
    parse_hugmp_csv(s, "f.csv");
    ADD_FAILURE() << "accepted: " << replacement;
  } catch (const IoError& e) {
    const std::string msg = e.what();
    EXPECT_EQ(msg.rfind("f.csv:" + std::to_string(line) + ": ", 0), 0u) << msg;
    EXPECT_NE(msg.find(what), std::string::npos) << msg;
  }
}

TEST(HugmpCsv, RejectsMalformedInputNamingFileAndLine) {
  expect_rejected(1, "task,repetition,motion_id,from,to,sample,q1,q2,q3,q4", "bad header");
  expect_rejected(3, "4,2,19,R,1,1,-20,abc,-10,40", "q2_sh_flex_ext_deg");
  expect_rejected(3, "4,2,19,R,1,1,-20,nan,-10,40", "q2_sh_flex_ext_deg");
  expect_rejected(3, "4,2,19,R,1,1,-20,inf,-10,40", "q2_sh_flex_ext_deg");
  expect_rejected(3, "4,2,19,R,1,1,-20,-30,-10", "fields");
  expect_rejected(3, "4,2,19,R,1,1,-20,-30,-10,40,7", "fields");
  expect_rejected(3, "4,2,19,R,1,5,-20,-30,-10,40", "out of order");
  expect_rejected(3, "4,2,19,R,1,0,-20,-30,-10,40", "out of order");
  expect_rejected(3, "4,2,19,R,1,1,-20,-30,-10,4000", "exceeds");
  expect_rejected(3, "4,2,19,R,1,99999999999,-20,-30,-10,40", "sample");
  expect_rejected(3, "4,2,19,R,2,1,-20,-30,-10,40", "from/to changes");
  expect_rejected(3, "4,2,19,Q,1,1,-20,-30,-10,40", "posture code");
  expect_rejected(3, "4,-2,19,R,1,1,-20,-30,-10,40", "repetition");
  expect_rejected(5, "4,2,20,1,R,3,-30,-40,-8,45", "start at sample 0");
  expect_rejected(7, "4,2,19,1,R,0,-17,-7,-11,33", "appears twice");
  expect_rejected(6, "4,2,20,1,R,5,-17,-7,-11,33", "out of order");
  expect_rejected(5, "4,2,21,1,R,1,-30,-40,-8,45", "start at sample 0");
  EXPECT_THROW(parse_hugmp_csv("", "f.csv"), IoError);
  EXPECT_THROW(parse_hugmp_csv(kHeader, "f.csv"), IoError);
  EXPECT_THROW(parse_hugmp_csv(std::string(kHeader) + "4,2,19,R,1,0,1,2,3,4\n", "f.csv"), IoError);  // one sample
  EXPECT_THROW(read_hugmp_csv("/nonexistent/S01_trajs.csv"), IoError);
  HugmpOptions bad;
  bad.rate_hz = -1;
  EXPECT_THROW(parse_hugmp_csv(two_motions(), "f.csv", bad), IoError);
}

TEST(HugmpCsv, NeverCrashesOnTruncationsAndByteFlips) {
  const std::string good = two_motions();
  int rejected = 0;
  for (std::size_t cut = 0; cut < good.size(); cut += 7) {
    try {
      parse_hugmp_csv(good.substr(0, cut), "f.csv");
    } catch (const IoError&) {
      ++rejected;
    }
  }
  for (std::size_t i = 0; i < good.size(); i += 3) {
    std::string s = good;
    s[i] = static_cast<char>(s[i] ^ 0x5A);
    try {
      const auto ms = parse_hugmp_csv(s, "f.csv");
      for (const Motion& m : ms) EXPECT_TRUE(m.validate().empty());
    } catch (const IoError&) {
      ++rejected;
    }
  }
  EXPECT_GT(rejected, 10);
}

TEST(HugmpSelection, FiltersByEveryField) {
  const auto ms = parse_hugmp_csv(two_motions(), "S02_trajs.csv");
  HugmpSelection s;
  EXPECT_EQ(select_motions(ms, s).size(), 2u);
  s.kind = "return";
  ASSERT_EQ(select_motions(ms, s).size(), 1u);
  EXPECT_EQ(select_motions(ms, s)[0].tags.at("motion_id"), "20");
  s = {};
  s.motion_id = 19;
  EXPECT_EQ(select_motions(ms, s).size(), 1u);
  s.subject = "S01";
  EXPECT_TRUE(select_motions(ms, s).empty());
  s = {};
  s.task = 4;
  s.repetition = 2;
  s.to = "R";
  EXPECT_EQ(select_motions(ms, s).size(), 1u);
  s.repetition = 3;
  EXPECT_TRUE(select_motions(ms, s).empty());
}

TEST(HugmpConcatenation, ReachAndReturnSwitchAtTheReachLength) {
  const auto ms = parse_hugmp_csv(two_motions(), "S02_trajs.csv");
  const SegmentedMotion sm = hugmp_reach_and_return(ms, "S02", 4, 2, 19);
  EXPECT_EQ(sm.motion.frames(), 6);
  EXPECT_EQ(sm.motion.name, "S02_t4_r02_m19+20");
  ASSERT_EQ(sm.task.targets.size(), 2u);
  EXPECT_EQ(sm.task.targets[0].begin_frame, 0);
  EXPECT_EQ(sm.task.targets[1].begin_frame, 3);
  EXPECT_TRUE(sm.task.validate().empty());
  EXPECT_TRUE(sm.task.targets[0].target.isApprox(ms[0].end_effector(2)));
  EXPECT_TRUE(sm.task.targets[1].target.isApprox(ms[1].end_effector(2)));
  EXPECT_EQ(sm.motion.tags.at("target"), "1");
  EXPECT_EQ(sm.motion.angles.cols(), 6);
  EXPECT_THROW(hugmp_reach_and_return(ms, "S02", 4, 2, 20), InputError);
  EXPECT_THROW(hugmp_reach_and_return(ms, "S01", 4, 2, 19), InputError);
}

TEST(HugmpShared, SubjectOneMatchesTheManifest) {
  SYNERGY_REQUIRE_MOCAP("hug_mp/csv/S01_trajs.csv");
  const std::string dir = (testing::mocap_dir() / "hug_mp").string();
  HugmpOptions o;
  o.table = read_hugmp_motions(dir + "/motions.csv");
  EXPECT_EQ(o.table.size(), 30u);
  const auto ms = read_hugmp_csv(dir + "/csv/S01_trajs.csv", o);
  ASSERT_EQ(ms.size(), 300u);  // SOURCES.md: S01, 300 motions, 50,372 samples, 97/166/256
  std::vector<int> n;
  long total = 0;
  for (const Motion& m : ms) {
    n.push_back(m.frames());
    total += m.frames();
    ASSERT_TRUE(m.validate().empty()) << m.name;
  }
  std::sort(n.begin(), n.end());
  EXPECT_EQ(total, 50372);
  EXPECT_EQ(n.front(), 97);
  EXPECT_EQ(n.back(), 256);
  EXPECT_EQ(n[n.size() / 2 - 1], 166);
  HugmpSelection s;
  s.kind = "reach";
  EXPECT_EQ(select_motions(ms, s).size(), 100u);  // 10 reach ids × 10 repetitions
  s.kind = "drinking_to_mouth";
  EXPECT_EQ(select_motions(ms, s).size(), 10u);
  // Rest (the start of a reach) is below the shoulder; the mouth (end of motion 27) is far above it.
  s = {};
  s.motion_id = 27;
  const auto drink = select_motions(ms, s);
  ASSERT_EQ(drink.size(), 10u);
  for (const Motion& m : drink) EXPECT_GT(m.end_effector(m.frames() - 1).z(), m.end_effector(0).z() + 0.2) << m.name;
  const SegmentedMotion pair = hugmp_reach_and_return(ms, "S01", 4, 1, 19);
  s = {};
  s.subject = "S01";
  s.task = 4;
  s.repetition = 1;
  s.motion_id = 19;
  const auto reach = select_motions(ms, s);
  ASSERT_EQ(reach.size(), 1u);
  EXPECT_EQ(pair.task.targets[1].begin_frame, reach[0].frames());
  EXPECT_EQ(pair.motion.frames(), reach[0].frames() + select_motions(ms, {.subject = {}, .task = 4, .repetition = 1,
                                                                            .motion_id = 20, .kind = {}, .to = {}})[0].frames());
}

TEST(HugmpShared, GenericLoaderReadsHugmpCsvWithItsTable) {
  SYNERGY_REQUIRE_MOCAP("hug_mp/csv/S02_trajs.csv");
  const auto ms = load_any_motion((testing::mocap_dir() / "hug_mp/csv/S02_trajs.csv").string());
  ASSERT_EQ(ms.size(), 300u);
  HugmpSelection s;
  s.kind = "shoulder_touch";  // only in motions.csv, so the table was found
  EXPECT_EQ(select_motions(ms, s).size(), 10u);
  EXPECT_EQ(ms[0].tags.at("subject"), "S02");
}

TEST(HugmpShared, DirectoryReaderLoadsEverySubject) {
  SYNERGY_REQUIRE_MOCAP("hug_mp/csv");
  const auto ms = read_hugmp_dir((testing::mocap_dir() / "hug_mp").string());
  std::map<std::string, int> per;
  for (const Motion& m : ms) ++per[m.tags.at("subject")];
  // SOURCES.md: 300, 300, 308, 314, 300 motions.
  EXPECT_EQ(per["S01"], 300);
  EXPECT_EQ(per["S02"], 300);
  EXPECT_EQ(per["S03"], 308);
  EXPECT_EQ(per["S04"], 314);
  EXPECT_EQ(per["S05"], 300);
}


TEST(HugmpFormat, ItsOptionsReachTheReaderAndUnknownOnesAreRefused) {
  const std::filesystem::path dir =
      std::filesystem::path(::testing::TempDir()) / ("hugmp_format_" + std::to_string(::getpid()));
  std::filesystem::create_directories(dir);
  const std::string file = (dir / "S01_trajs.csv").string();
  std::ofstream(file) << kHeader << "4,1,19,R,1,0,0,0,0,0\n4,1,19,R,1,1,0,0,0,0\n";
  LoadOptions o;
  o.format_options = {{"upper_arm", 0.25}, {"forearm_hand", 0.40}};
  const Motion m = load_any_motion(file, o).at(0);
  EXPECT_TRUE(m.end_effector(0).isApprox(Eigen::Vector3d(0, 0, -0.65), 1e-12));
  o.format_options = {{"upper_arm", 3.0}};
  EXPECT_THROW(load_any_motion(file, o), InputError);
  o.format_options = {{"bogus", 1.0}};
  try {
    load_any_motion(file, o);
    ADD_FAILURE() << "bogus accepted";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("hugmp: bogus: unknown option (known: upper_arm,"), std::string::npos)
        << e.what();
  }
  std::filesystem::remove_all(dir);
}

}  // namespace
}  // namespace synergy::io
