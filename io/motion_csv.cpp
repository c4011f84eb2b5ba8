#include <synergy/io/motion_csv.hpp>

#include <charconv>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <optional>
#include <sstream>
#include <vector>

#include <synergy/io/csv_field.hpp>
#include <synergy/io/text_file.hpp>

namespace synergy::io {
namespace {

void put(std::ostream& out, double x) {
  char buf[32];
  std::snprintf(buf, sizeof buf, "%.17g", x);
  out << buf;
}

std::vector<std::string_view> split(std::string_view line) {
  std::vector<std::string_view> cells;
  size_t pos = 0;
  while (true) {
    const size_t comma = line.find(',', pos);
    std::string_view cell = line.substr(pos, comma == std::string_view::npos ? std::string_view::npos : comma - pos);
    while (!cell.empty() && (cell.front() == ' ' || cell.front() == '\t')) cell.remove_prefix(1);
    while (!cell.empty() && (cell.back() == ' ' || cell.back() == '\t' || cell.back() == '\r')) cell.remove_suffix(1);
    cells.push_back(cell);
    if (comma == std::string_view::npos) break;
    pos = comma + 1;
  }
  return cells;
}

bool ends_with(std::string_view s, std::string_view suffix) {
  return s.size() >= suffix.size() && s.substr(s.size() - suffix.size()) == suffix;
}

}  // namespace

Motion parse_motion_csv(std::string_view text, const std::string& source) {
  std::vector<std::string_view> lines;
  {
    size_t pos = 0;
    while (pos < text.size()) {
      size_t nl = text.find('\n', pos);
      if (nl == std::string_view::npos) nl = text.size();
      lines.push_back(text.substr(pos, nl - pos));
      pos = nl + 1;
    }
  }
  while (!lines.empty() && split(lines.back()).size() == 1 && split(lines.back())[0].empty()) lines.pop_back();
  if (lines.empty()) throw IoError(where(source, 1, "empty file, expected the header 'frame,time_s,…'"));
  const std::vector<std::string_view> header = split(lines[0]);
  if (header.size() < 2 || header[0] != "frame" || header[1] != "time_s")
    throw IoError(where(source, 1, "header must start with 'frame,time_s', got '" + std::string(lines[0].substr(0, 60)) + "'"));
  std::vector<Role> roles;
  std::vector<std::string> dofs;
  size_t col = 2;
  for (; col + 2 < header.size(); col += 3) {
    const std::string_view h = header[col];
    if (!ends_with(h, "_x")) break;
    const std::string_view prefix = h.substr(0, h.size() - 2);
    const std::optional<Role> role = parse_role(prefix);
    if (!role) throw IoError(where(source, 1, "column " + std::to_string(col + 1) + ": '" + std::string(h) + "': unknown role '" + std::string(prefix) + "'"));
    if (header[col + 1] != std::string(prefix) + "_y" || header[col + 2] != std::string(prefix) + "_z")
      throw IoError(where(source, 1, "column " + std::to_string(col + 1) + ": '" + std::string(h) + "' must be followed by " + std::string(prefix) + "_y," + std::string(prefix) + "_z"));
    for (const Role r : roles)
      if (r == *role) throw IoError(where(source, 1, "role '" + std::string(prefix) + "' appears twice"));
    roles.push_back(*role);
  }
  for (; col < header.size(); ++col) {
    const std::string_view h = header[col];
    if (!ends_with(h, "_rad") || h.size() == 4)
      throw IoError(where(source, 1, "column " + std::to_string(col + 1) + ": '" + std::string(h) + "': expected <role>_x/_y/_z or <dof>_rad"));
    dofs.emplace_back(h.substr(0, h.size() - 4));
  }
  if (roles.empty()) throw IoError(where(source, 1, "no point columns (<role>_x,<role>_y,<role>_z)"));
  const int frames = static_cast<int>(lines.size()) - 1;
  if (frames < 1) throw IoError(where(source, 2, "no frames after the header"));
  Motion m;
  m.name = std::filesystem::path(source).stem().string();
  m.resize(frames, roles);
  if (!dofs.empty()) m.angles.resize(static_cast<Eigen::Index>(dofs.size()), frames);
  m.dof_names = dofs;
  m.tags["source"] = source;
  std::vector<double> times(static_cast<size_t>(frames));
  for (int f = 0; f < frames; ++f) {
    const long line = f + 2;
    const std::vector<std::string_view> cells = split(lines[static_cast<size_t>(f) + 1]);
    if (cells.size() != header.size())
      throw IoError(where(source, line, std::to_string(cells.size()) + " columns, the header has " + std::to_string(header.size())));
    std::vector<double> v(cells.size());
    for (size_t c = 0; c < cells.size(); ++c) {
      const std::string_view cell = cells[c];
      const auto [ptr, ec] = std::from_chars(cell.data(), cell.data() + cell.size(), v[c]);
      if (cell.empty() || ec != std::errc() || ptr != cell.data() + cell.size() || !std::isfinite(v[c]))
        throw IoError(where(source, line, "column " + std::to_string(c + 1) + " ('" + std::string(header[c]) + "'): '" + std::string(cell.substr(0, 40)) + "' is not a finite number"));
    }
    if (v[0] != f) throw IoError(where(source, line, "frame number " + std::string(cells[0]) + ", expected " + std::to_string(f)));
    times[static_cast<size_t>(f)] = v[1];
    for (int p = 0; p < m.points(); ++p)
      for (int c = 0; c < 3; ++c) m.point(f, p)[c] = v[2 + static_cast<size_t>(3 * p + c)];
    for (size_t k = 0; k < dofs.size(); ++k) m.angles(static_cast<Eigen::Index>(k), f) = v[2 + 3 * roles.size() + k];
  }
  if (frames > 1) {
    const double span = times.back() - times.front();
    if (!(span > 0.0)) throw IoError(where(source, frames + 1, "time_s does not increase"));
    double rate = (frames - 1) / span;
    const double rounded = std::round(rate * 1e6) / 1e6;  // undo the rounding of f / rate in the file
    if (std::abs(rounded - rate) <= 1e-9 * rate) rate = rounded;
    for (int f = 0; f < frames; ++f) {
      const double expected = times.front() + f / rate;
      if (std::abs(times[static_cast<size_t>(f)] - expected) > 1e-6 + 1e-3 / rate)
        throw IoError(where(source, f + 2, "time_s " + std::to_string(times[static_cast<size_t>(f)]) +
                                               " is off the uniform grid of " + std::to_string(rate) + " Hz"));
    }
    m.rate_hz = rate;
  }
  if (const std::string e = m.validate(); !e.empty()) throw IoError(where(source, 0, e));
  return m;
}

Motion read_motion_csv(const std::string& path) { return parse_motion_csv(read_text_file(path), path); }

void write_motion_csv(std::ostream& out, const Motion& motion) {
  out << "frame,time_s";
  for (const Role r : motion.roles)
    for (const char* c : {"_x", "_y", "_z"}) out << ',' << role_name(r) << c;
  const bool angles = motion.angles.size() != 0;
  if (angles)
    for (Eigen::Index k = 0; k < motion.angles.rows(); ++k)
      out << ','
          << csv_field((static_cast<size_t>(k) < motion.dof_names.size() ? motion.dof_names[static_cast<size_t>(k)]
                                                                         : "dof" + std::to_string(k + 1)) +
                       "_rad");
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

void write_motion_csv(const std::string& path, const Motion& motion, ExistingOutput existing) {
  std::ostringstream out;
  write_motion_csv(out, motion);
  write_text_file_atomic(path, out.str(), existing);
}

}  // namespace synergy::io
