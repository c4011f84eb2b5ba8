// The board test: it decides the HuG-MP axis conventions. The mean end positions of all motions
// ending at a board target (to = 1..12), pooled over S01–S05, must lie on a plane (fit RMS ≤ 1.5 cm)
// facing the subject (normal within 25° of +x), rows level (heights within 5 cm; 1–4 top, 5–8
// middle, 9–12 bottom, top above bottom), columns evenly spaced (coefficient of variation of
// neighbour distances ≤ 0.3) and target 1 on the subject's left (+y of target 4). Alternative sign
// or axis conventions fail it (checked below), so the test can fail.
#include <cmath>
#include <iomanip>
#include <iostream>
#include <map>
#include <numbers>
#include <sstream>

#include <Eigen/Eigenvalues>
#include <gtest/gtest.h>

#include <synergy/io/hugmp.hpp>
#include "tests/test_support.hpp"

namespace synergy::io {
namespace {

struct BoardFigures {
  int targets = 0;
  double plane_rms = 0;                // m
  double row_spread[3] = {0, 0, 0};    // max − min height per row (m), 0 when the row is empty
  int row_count[3] = {0, 0, 0};
  double spacing_cv = 0;               // neighbour distances within rows
  double mean_spacing = 0;             // m
  double normal_angle_deg = 0;         // to +x
  double left_of_4 = 0;                // y(1) − y(4), m
  double top_above_bottom = 0;         // mean z of the top row − bottom row, m
  bool pass() const {
    bool ok = plane_rms <= 0.015 && spacing_cv <= 0.3 && normal_angle_deg <= 25.0 && left_of_4 > 0 &&
              top_above_bottom > 0 && targets >= 6;
    for (int r = 0; r < 3; ++r) ok = ok && row_spread[r] <= 0.05;
    return ok;
  }
  std::string text() const {
    std::ostringstream s;
    s << std::fixed << std::setprecision(4) << "targets=" << targets << " plane_rms_m=" << plane_rms
      << " row_spread_m(top,middle,bottom)=" << row_spread[0] << "," << row_spread[1] << "," << row_spread[2]
      << " (targets per row " << row_count[0] << "," << row_count[1] << "," << row_count[2] << ")"
      << " spacing_cv=" << spacing_cv << " mean_spacing_m=" << mean_spacing << std::setprecision(2)
      << " normal_angle_deg=" << normal_angle_deg << std::setprecision(4) << " y1_minus_y4_m=" << left_of_4
      << " top_minus_bottom_m=" << top_above_bottom;
    return s.str();
  }
};

std::map<int, Eigen::Vector3d> mean_end_positions(const std::vector<Motion>& motions) {
  std::map<int, Eigen::Vector3d> sum;
  std::map<int, int> count;
  for (const Motion& m : motions) {
    const std::string& to = m.tags.at("to");
    if (to.empty() || to[0] < '0' || to[0] > '9') continue;
    const int t = std::stoi(to);
    if (!sum.count(t)) sum[t].setZero();
    sum[t] += m.end_effector(m.frames() - 1);
    ++count[t];
  }
  for (auto& [t, s] : sum) s /= count[t];
  return sum;
}

BoardFigures board_figures(const std::map<int, Eigen::Vector3d>& p) {
  BoardFigures b;
  b.targets = static_cast<int>(p.size());
  Eigen::Vector3d c = Eigen::Vector3d::Zero();
  for (const auto& [t, x] : p) c += x;
  c /= static_cast<double>(p.size());
  Eigen::Matrix3d cov = Eigen::Matrix3d::Zero();
  for (const auto& [t, x] : p) cov += (x - c) * (x - c).transpose();
  cov /= static_cast<double>(p.size());
  const Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d> es(cov);
  b.plane_rms = std::sqrt(std::max(0.0, es.eigenvalues()[0]));
  const Eigen::Vector3d normal = es.eigenvectors().col(0);
  b.normal_angle_deg = std::acos(std::min(1.0, std::abs(normal.x()))) * 180.0 / std::numbers::pi;
  std::vector<double> gaps;
  double row_z[3] = {0, 0, 0};
  for (int r = 0; r < 3; ++r) {
    double lo = 1e9, hi = -1e9;
    for (int col = 0; col < 4; ++col) {
      const int t = 4 * r + col + 1;
      if (!p.count(t)) continue;
      lo = std::min(lo, p.at(t).z());
      hi = std::max(hi, p.at(t).z());
      row_z[r] += p.at(t).z();
      ++b.row_count[r];
      if (col < 3 && p.count(t + 1)) gaps.push_back((p.at(t + 1) - p.at(t)).norm());
    }
    b.row_spread[r] = b.row_count[r] > 0 ? hi - lo : 0.0;
    if (b.row_count[r] > 0) row_z[r] /= b.row_count[r];
  }
  double mean = 0, var = 0;
  for (const double g : gaps) mean += g;
  mean /= static_cast<double>(gaps.size());
  for (const double g : gaps) var += (g - mean) * (g - mean);
  var /= static_cast<double>(gaps.size());
  b.mean_spacing = mean;
  b.spacing_cv = gaps.empty() ? 1e9 : std::sqrt(var) / mean;
  b.left_of_4 = p.count(1) && p.count(4) ? p.at(1).y() - p.at(4).y() : -1.0;
  b.top_above_bottom = b.row_count[0] && b.row_count[2] ? row_z[0] - row_z[2] : -1.0;
  return b;
}

std::vector<Motion> board_motions() {
  const auto all = read_hugmp_dir((testing::mocap_dir() / "hug_mp").string());
  std::vector<Motion> out;
  for (const Motion& m : all) {
    const std::string& s = m.tags.at("subject");
    if (s >= "S01" && s <= "S05") out.push_back(m);
  }
  return out;
}

/// The HuG-MP chain with one DoF's axis replaced (an alternative convention).
Chain variant(int dof, const Eigen::Vector3d& axis) {
  std::vector<Joint> joints = hugmp_chain().joints();
  int k = 0;
  for (Joint& j : joints)
    for (Dof& d : j.dofs)
      if (k++ == dof) d.axis = axis;
  return Chain("variant", joints, hugmp_chain().end_offset());
}

TEST(HugmpBoard, MeanEndPositionsFormTheBoardInFront) {
  SYNERGY_REQUIRE_MOCAP("hug_mp/csv");
  const auto motions = board_motions();
  const auto p = mean_end_positions(motions);
  const BoardFigures b = board_figures(p);
  std::cout << "[board] S01-S05, " << motions.size() << " motions: " << b.text() << "\n";
  for (const auto& [t, x] : p)
    std::cout << "[board] target " << t << ": " << x.transpose() << " m\n";
  ::testing::Test::RecordProperty("board_plane_rms_m", std::to_string(b.plane_rms));
  ::testing::Test::RecordProperty("board_row_spread_top_m", std::to_string(b.row_spread[0]));
  ::testing::Test::RecordProperty("board_row_spread_bottom_m", std::to_string(b.row_spread[2]));
  ::testing::Test::RecordProperty("board_spacing_cv", std::to_string(b.spacing_cv));
  ::testing::Test::RecordProperty("board_normal_angle_deg", std::to_string(b.normal_angle_deg));
  EXPECT_LE(b.plane_rms, 0.015);
  for (int r = 0; r < 3; ++r) EXPECT_LE(b.row_spread[r], 0.05) << "row " << r;
  EXPECT_LE(b.spacing_cv, 0.3);
  EXPECT_LE(b.normal_angle_deg, 25.0);
  EXPECT_GT(b.left_of_4, 0.0);
  EXPECT_GT(b.top_above_bottom, 0.0);
  EXPECT_GE(b.targets, 8);  // the data reach 1–4 and 9–12 (no motion ends in the middle row)
  // The board is in front of the subject.
  for (const auto& [t, x] : p) EXPECT_GT(x.x(), 0.3) << "target " << t;
  EXPECT_TRUE(b.pass());
}

TEST(HugmpBoard, OtherConventionsFailTheTest) {
  SYNERGY_REQUIRE_MOCAP("hug_mp/csv");
  std::vector<Motion> motions = board_motions();
  const Eigen::Vector3d X = Eigen::Vector3d::UnitX(), Y = Eigen::Vector3d::UnitY(), Z = Eigen::Vector3d::UnitZ();
  const struct {
    const char* what;
    int dof;
    Eigen::Vector3d axis;
  } variants[] = {{"q1 sign flipped", 0, -X}, {"q2 sign flipped", 1, -Y}, {"q3 sign flipped", 2, Z},
                  {"q4 sign flipped", 3, Y},  {"q1 about z", 0, Z},       {"q1 and q2 swapped (q1 about y)", 0, Y}};
  for (const auto& v : variants) {
    const Chain c = variant(v.dof, v.axis);
    std::vector<Motion> moved = motions;
    for (Motion& m : moved) hugmp_recompute_positions(c, m);
    const BoardFigures b = board_figures(mean_end_positions(moved));
    std::cout << "[board] variant " << v.what << ": " << b.text() << (b.pass() ? "  PASSES" : "  fails") << "\n";
    EXPECT_FALSE(b.pass()) << v.what;
  }
}

}  // namespace
}  // namespace synergy::io
