#include <synergy/io/archive_provenance.hpp>

#include <unistd.h>

#include <ctime>

#include <synergy/build_info.hpp>

namespace synergy::io {

std::string host_name() {
  char buf[256] = {};
  if (gethostname(buf, sizeof buf - 1) != 0) return "unknown";
  std::string h = buf;
  for (char& c : h)
    if (!((c >= 'a' && c <= 'z') || (c >= 'A' && c <= 'Z') || (c >= '0' && c <= '9') || c == '.' || c == '-')) c = '_';
  return h.empty() ? "unknown" : h;
}

void check_format(const h5::Group& root) {
  if (!root.has_attr("format_version")) throw IoError(root.where("not a synergy archive (no format_version)"));
  const std::int64_t v = root.attr_int("format_version");
  if (v > kArchiveFormatVersion)
    throw IoError(root.where("archive format " + std::to_string(v) + " is newer than this program's (" +
                             std::to_string(kArchiveFormatVersion) + ")"));
}


std::string utc_now() {
  const std::time_t now = std::time(nullptr);
  std::tm tm{};
  gmtime_r(&now, &tm);
  char buf[32];
  std::strftime(buf, sizeof buf, "%Y-%m-%dT%H:%M:%SZ", &tm);
  return buf;
}

Provenance current_provenance() {
  Provenance p;
  p.program_version = build_info::kVersion;
  p.git_commit = build_info::kGitCommit;
  p.git_dirty = build_info::kGitDirty;
  p.hdf5_version = h5::library_version();
  p.host = host_name();
  p.start_time = utc_now();
  return p;
}

void write_provenance(const h5::Group& root, const Provenance& p) {
  root.set_attr("format_version", p.format_version);
  root.set_attr("program_version", p.program_version);
  root.set_attr("git_commit", p.git_commit);
  root.set_attr("git_dirty", p.git_dirty);
  root.set_attr("hdf5_version", p.hdf5_version);
  root.set_attr("host", p.host);
  root.set_attr("start_time", p.start_time);
  root.set_attr("end_time", p.end_time);
  root.set_attr("study_file", p.study_file);
  root.set_attr("resolved_config", p.resolved_config);
  root.set_attr("master_seed", p.master_seed);
}

Provenance read_provenance(const h5::Group& root) {
  check_format(root);
  Provenance p;
  p.format_version = static_cast<int>(root.attr_int("format_version"));
  p.program_version = root.attr_string("program_version");
  p.git_commit = root.attr_string("git_commit");
  p.git_dirty = root.attr_bool("git_dirty");
  p.hdf5_version = root.attr_string("hdf5_version");
  p.host = root.attr_string("host");
  p.start_time = root.attr_string("start_time");
  p.end_time = root.attr_string("end_time");
  p.study_file = root.attr_string("study_file");
  p.resolved_config = root.attr_string("resolved_config");
  p.master_seed = root.attr_uint("master_seed");
  return p;
}

}  // namespace synergy::io
