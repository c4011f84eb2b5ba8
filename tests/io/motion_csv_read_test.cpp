#include <synergy/io/motion_csv.hpp>

#include <sstream>

#include <gtest/gtest.h>

#include <synergy/core/controller.hpp>
#include <synergy/io/text_file.hpp>

namespace synergy::io {
namespace {

Motion synthesised(double rate) {
  const Chain chain = default_arm_chain();
  auto model = make_synergy_model("SB");
  auto ik = make_ik_optimiser("JT");
  ControllerOptions o;
  o.rate_hz = rate;
  Task task;
  task.targets.push_back({Eigen::Vector3d(0.3, -0.25, -0.1), -1});
  VectorQ q0 = VectorQ::Zero(7);
  q0[5] = 0.4;
  return synthesize_frames(chain, q0, task, *ik, *model, model->neutral(7), o, 37);
}

/// `text` with the cell at (1-based line, 0-based column) replaced.
std::string with_cell(const std::string& text, int line, int column, const std::string& value) {
  size_t start = 0;
  for (int l = 1; l < line; ++l) start = text.find('\n', start) + 1;
  for (int c = 0; c < column; ++c) start = text.find(',', start) + 1;
  const size_t end = text.find_first_of(",\n", start);
  return text.substr(0, start) + value + text.substr(end);
}

std::string csv(const Motion& m) {
  std::ostringstream out;
  write_motion_csv(out, m);
  return out.str();
}

TEST(MotionCsvRead, ReadsBackWhatWasWritten) {
  for (const double rate : {100.0, 120.0, 30.0, 59.94}) {
    const Motion m = synthesised(rate);
    const Motion r = parse_motion_csv(csv(m), "dir/reach.csv");
    EXPECT_EQ(r.name, "reach");
    EXPECT_EQ(r.tags.at("source"), "dir/reach.csv");
    EXPECT_DOUBLE_EQ(r.rate_hz, rate);
    EXPECT_EQ(r.roles, m.roles);
    EXPECT_EQ(r.positions, m.positions);
    EXPECT_EQ(r.angles, m.angles);
    EXPECT_EQ(r.dof_names, m.dof_names);
  }
  Motion no_angles = synthesised(100.0);
  no_angles.angles.resize(0, 0);
  const Motion r = parse_motion_csv(csv(no_angles), "x.csv");
  EXPECT_EQ(r.angles.size(), 0);
  EXPECT_EQ(r.positions, no_angles.positions);
  // Windows line ends and a trailing blank line are fine.
  std::string crlf;
  for (const char c : csv(synthesised(100.0))) crlf += c == '\n' ? std::string("\r\n") : std::string(1, c);
  EXPECT_EQ(parse_motion_csv(crlf + "\r\n", "w.csv").positions, synthesised(100.0).positions);
}

TEST(MotionCsvRead, BadInputNamesFileLineAndProblem) {
  const std::string good = csv(synthesised(100.0));
  const size_t l2 = good.find('\n') + 1, l3 = good.find('\n', l2) + 1;
  struct Case {
    std::string text;
    std::string expect;
  };
  std::string ragged = good;
  ragged.insert(l3 - 1, ",7");
  const std::string word = with_cell(good, 2, 3, "abc");
  const std::string inf = with_cell(good, 3, 9, "inf");
  std::string order = good;
  order[l3] = '5';
  std::string offgrid = good;
  offgrid.replace(l3 + 2, 4, "0.02");  // frame 1 at 0.02 s instead of 0.01 s
  const Case cases[] = {
      {"", "m.csv:1: empty file"},
      {"time,frame\n0,0\n", "m.csv:1: header must start with 'frame,time_s'"},
      {"frame,time_s,knee_x,knee_y,knee_z\n0,0,1,2,3\n", "m.csv:1: column 3: 'knee_x': unknown role 'knee'"},
      {"frame,time_s,wrist_x,wrist_z,wrist_y\n0,0,1,2,3\n", "m.csv:1: column 3: 'wrist_x' must be followed by"},
      {"frame,time_s,wrist_x,wrist_y,wrist_z,wrist_x,wrist_y,wrist_z\n0,0,1,2,3,1,2,3\n", "appears twice"},
      {"frame,time_s,wrist_x,wrist_y,wrist_z,speed\n0,0,1,2,3,4\n", "m.csv:1: column 6: 'speed'"},
      {"frame,time_s\n0,0\n", "m.csv:1: no point columns"},
      {"frame,time_s,wrist_x,wrist_y,wrist_z\n", "m.csv:2: no frames"},
      {ragged, "m.csv:2: "},
      {word, "m.csv:2: column 4 ('clavicle_y'): 'abc' is not a finite number"},
      {inf, "m.csv:3: column 10 ('elbow_y'): 'inf' is not a finite number"},
      {order, "m.csv:3: frame number 5, expected 1"},
      {offgrid, "off the uniform grid"},
  };
  for (const Case& c : cases) {
    try {
      parse_motion_csv(c.text, "m.csv");
      ADD_FAILURE() << "accepted: " << c.expect;
    } catch (const IoError& e) {
      EXPECT_NE(std::string(e.what()).find(c.expect), std::string::npos) << e.what() << "\n  expected: " << c.expect;
    }
  }
  EXPECT_THROW(read_motion_csv("/nonexistent/motion.csv"), IoError);
}

}  // namespace
}  // namespace synergy::io
