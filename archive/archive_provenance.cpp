#include <synergy/archive/archive_provenance.hpp>

#include <fstream>
#include <sstream>

#include <unistd.h>

#include <ctime>

#include <synergy/build_info.hpp>

namespace synergy::archive {

std::string host_name() {
  char buf[256] = {};
  if (gethostname(buf, sizeof buf - 1) != 0) return "unknown";
  std::string h = buf;
  for (char& c : h)
    if (!((c >= 'a' && c <= 'z') || (c >= 'A' && c <= 'Z') || (c >= '0' && c <= '9') || c == '.' || c == '-')) c = '_';
  return h.empty() ? "unknown" : h;
}

void check_format(const h5::Group& root) {
  if (!root.has_attr("format_version")) throw io::IoError(root.where("not a synergy archive (no format_version)"));
  // Format 2 files say what they are; format 1 archives may not.
  if (root.has_attr("format")) {
    const std::string f = root.attr_string("format");
    if (f != "synergy-archive" && f != "synergy-run" && f != "synergy-motion" && f != "synergy-provenance")
      throw io::IoError(root.where("format '" + f + "' is not a synergy archive's (synergy-archive, -run, -motion or -provenance)"));
  }
  const std::int64_t v = root.attr_int("format_version");
  if (v > kArchiveFormatVersion)
    throw io::IoError(root.where("archive format " + std::to_string(v) + " is newer than this program's (" +
                             std::to_string(kArchiveFormatVersion) + ")"));
}


std::string cpu_model() {
  static const std::string model = [] {
  std::ifstream in("/proc/cpuinfo");
  for (std::string line; std::getline(in, line);)
    if (line.rfind("model name", 0) == 0) {
      const std::size_t colon = line.find(':');
      if (colon == std::string::npos) break;
      std::string v = line.substr(colon + 1);
      const std::size_t a = v.find_first_not_of(" \t"), b = v.find_last_not_of(" \t\r");
      return a == std::string::npos ? std::string() : v.substr(a, b - a + 1);
    }
  return std::string();
  }();
  return model;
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
  if (p.ranks > 0) {
    root.set_attr("mpi_ranks", static_cast<std::int64_t>(p.ranks));
    std::string hosts;
    for (const std::string& h : p.hosts) hosts += (hosts.empty() ? "" : ",") + h;
    root.set_attr("mpi_hosts", hosts);
  }
  if (!p.data_root.empty()) {
    root.set_attr("data_root", p.data_root);
    root.set_attr("data_root_origin", p.data_root_origin);
  }
  if (!p.captures.empty()) {
    const h5::Group g = root.create_group("captures");
    std::vector<std::string> paths, digests;
    std::vector<std::int64_t> bytes;
    for (const io::FileDigest& f : p.captures) {
      paths.push_back(f.path);
      digests.push_back(f.sha256);
      bytes.push_back(static_cast<std::int64_t>(f.bytes));
    }
    g.write_strings("path", paths);
    g.write_strings("sha256", digests);
    g.write_ints("bytes", bytes);
  }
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
  if (root.has_attr("mpi_ranks")) {
    const std::int64_t ranks = root.attr_int("mpi_ranks");
    if (ranks < 1 || ranks > 1'000'000) throw io::IoError(root.where("mpi_ranks: " + std::to_string(ranks) + ": out of range"));
    p.ranks = static_cast<int>(ranks);
    std::stringstream hosts(root.attr_string("mpi_hosts"));
    for (std::string h; std::getline(hosts, h, ',');)
      if (!h.empty()) p.hosts.push_back(h);
  }
  if (root.has_attr("data_root")) {
    p.data_root = root.attr_string("data_root");
    if (root.has_attr("data_root_origin")) p.data_root_origin = root.attr_string("data_root_origin");
  }
  if (root.has_group("captures")) {
    const h5::Group g = root.open_group("captures");
    const std::vector<std::string> paths = g.read_strings("path"), digests = g.read_strings("sha256");
    const std::vector<std::int64_t> bytes = g.read_ints("bytes").data;
    if (digests.size() != paths.size() || bytes.size() != paths.size())
      throw io::IoError(g.where("path, sha256 and bytes differ in length"));
    for (std::size_t i = 0; i < paths.size(); ++i) {
      bool hex = digests[i].size() == 64;
      for (const char c : digests[i]) hex = hex && ((c >= '0' && c <= '9') || (c >= 'a' && c <= 'f'));
      if (!hex || bytes[i] < 0) throw io::IoError(g.where("capture " + std::to_string(i) + ": malformed digest or size"));
      p.captures.push_back({paths[i], digests[i], static_cast<std::uint64_t>(bytes[i])});
    }
  }
  return p;
}

}  // namespace synergy::archive
