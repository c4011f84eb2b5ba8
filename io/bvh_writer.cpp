#include <synergy/io/bvh_writer.hpp>

#include <cmath>
#include <cstdio>
#include <sstream>

#include <synergy/io/text_file.hpp>

namespace synergy::io {

std::string BvhWriteOptions::validate() const {
  if (!std::isfinite(metres_per_unit) || metres_per_unit <= 0.0)
    return "metres_per_unit must be finite and > 0, got " + std::to_string(metres_per_unit);
  return {};
}

std::string bvh_joint_name(Role role) { return std::string(role_name(role)); }

namespace {

void put(std::ostream& out, double x) {
  char buf[32];
  std::snprintf(buf, sizeof buf, "%.17g", x == 0.0 ? 0.0 : x);
  out << buf;
}

}  // namespace

void write_motion_bvh(std::ostream& out, const Motion& motion, const BvhWriteOptions& options) {
  if (const std::string e = options.validate(); !e.empty()) throw IoError("BVH writer: " + e);
  if (const std::string e = motion.validate(); !e.empty())
    throw IoError("BVH writer: motion '" + motion.name + "': " + e);
  const int points = motion.points();
  const auto indent = [&](int depth) { return std::string(static_cast<std::size_t>(depth), '\t'); };
  out << "HIERARCHY\nROOT trunk\n{\n\tOFFSET 0 0 0\n\tCHANNELS 3 Xposition Yposition Zposition\n";
  const double k = 1.0 / options.metres_per_unit;
  // BVH's convention is Y up: file (X, Y, Z) = trunk (y left, z up, x forward).
  const auto bvh = [](const Eigen::Vector3d& t) { return Eigen::Vector3d(t.y(), t.z(), t.x()); };
  // OFFSETs: the first frame's displacements, a rest pose that viewers can draw (the channels
  // replace them, so they do not enter the positions).
  for (int p = 0; p < points; ++p) {
    const std::string in = indent(p + 1);
    const Eigen::Vector3d d = bvh(motion.point(0, p) - (p > 0 ? Eigen::Vector3d(motion.point(0, p - 1)) : Eigen::Vector3d::Zero())) * k;
    out << in << "JOINT " << bvh_joint_name(motion.roles[static_cast<std::size_t>(p)]) << "\n" << in << "{\n" << in << "\tOFFSET";
    for (int c = 0; c < 3; ++c) {
      out << ' ';
      put(out, d[c]);
    }
    out << "\n" << in << "\tCHANNELS 3 Xposition Yposition Zposition\n";
  }
  // The end site repeats the last point's direction at a tenth of its length, so the last bone is visible.
  const Eigen::Vector3d tip = points > 1 ? Eigen::Vector3d(bvh(motion.point(0, points - 1) - motion.point(0, points - 2)) * 0.1 * k)
                                         : Eigen::Vector3d(0, 0.01 * k, 0);
  out << indent(points + 1) << "End Site\n" << indent(points + 1) << "{\n" << indent(points + 1) << "\tOFFSET";
  for (int c = 0; c < 3; ++c) {
    out << ' ';
    put(out, tip[c]);
  }
  out << "\n" << indent(points + 1) << "}\n";
  for (int p = points; p >= 0; --p) out << indent(p) << "}\n";
  out << "MOTION\nFrames: " << motion.frames() << "\nFrame Time: ";
  put(out, 1.0 / motion.rate_hz);
  out << "\n";
  for (int f = 0; f < motion.frames(); ++f) {
    out << "0 0 0";
    Eigen::Vector3d prev = Eigen::Vector3d::Zero();
    for (int p = 0; p < points; ++p) {
      const Eigen::Vector3d x = bvh(motion.point(f, p)) * k;
      const Eigen::Vector3d d = x - prev;
      for (int c = 0; c < 3; ++c) {
        out << ' ';
        put(out, d[c]);
      }
      prev = x;
    }
    out << "\n";
  }
}

void write_motion_bvh(const std::string& path, const Motion& motion, const BvhWriteOptions& options,
                      ExistingOutput existing) {
  std::ostringstream out;
  write_motion_bvh(out, motion, options);
  write_text_file_atomic(path, out.str(), existing);
}

}  // namespace synergy::io
