#include "io/motion_csv.hpp"

#include <cstdio>
#include <sstream>

#include "io/text_file.hpp"

namespace synergy::io {
namespace {

void put(std::ostream& out, double x) {
  char buf[32];
  std::snprintf(buf, sizeof buf, "%.17g", x);
  out << buf;
}

}  // namespace

void write_motion_csv(std::ostream& out, const Motion& motion) {
  out << "frame,time_s";
  for (const Role r : motion.roles)
    for (const char* c : {"_x", "_y", "_z"}) out << ',' << role_name(r) << c;
  const bool angles = motion.angles.size() != 0;
  if (angles)
    for (Eigen::Index k = 0; k < motion.angles.rows(); ++k)
      out << ',' << (static_cast<size_t>(k) < motion.dof_names.size() ? motion.dof_names[static_cast<size_t>(k)]
                                                                     : "dof" + std::to_string(k + 1))
          << "_rad";
  out << '\n';
  for (int f = 0; f < motion.frames(); ++f) {
    out << f << ',';
    put(out, f / motion.rate_hz);
    for (int p = 0; p < motion.points(); ++p)
      for (int c = 0; c < 3; ++c) {
        out << ',';
        put(out, motion.point(f, p)[c]);
      }
    if (angles)
      for (Eigen::Index k = 0; k < motion.angles.rows(); ++k) {
        out << ',';
        put(out, motion.angles(k, f));
      }
    out << '\n';
  }
}

void write_motion_csv(const std::string& path, const Motion& motion) {
  std::ostringstream out;
  write_motion_csv(out, motion);
  write_text_file_atomic(path, out.str());
}

}  // namespace synergy::io
