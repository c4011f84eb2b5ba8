#include <synergy/study/fingerprint.hpp>

#include <algorithm>
#include <filesystem>
#include <map>
#include <set>

#include <synergy/io/sha256.hpp>

namespace synergy::study {
namespace fs = std::filesystem;

std::string settings_fingerprint(const StudyConfig& study, const std::string& searcher) {
  return io::sha256_hex(run_settings_text(study, searcher));
}

namespace {

/// The samples of a motion given in memory, as raw binary64: what stands for its file's bytes.
std::string motion_digest(const Motion& m) {
  io::Sha256 h;
  h.update(&m.rate_hz, sizeof m.rate_hz);
  h.update(m.positions.data(), static_cast<std::size_t>(m.positions.size()) * sizeof(double));
  h.update(m.angles.data(), static_cast<std::size_t>(m.angles.size()) * sizeof(double));
  return h.hex();
}

}  // namespace

std::string data_fingerprint(const std::vector<const TrainingGroup*>& groups) {
  std::set<std::string> digests;
  for (const TrainingGroup* g : groups)
    for (const TrainingMotion& m : g->motions) {
      if (m.files.empty()) digests.insert("memory " + motion_digest(m.captured));
      for (const io::FileDigest& f : m.files) digests.insert(f.sha256);
    }
  std::string text;
  for (const std::string& d : digests) text += d + "\n";
  return io::sha256_hex(text);
}

archive::Fingerprint run_fingerprint(const StudyConfig& study, const std::string& searcher,
                                     const std::vector<const TrainingGroup*>& groups) {
  return {settings_fingerprint(study, searcher), data_fingerprint(groups)};
}

std::vector<io::FileDigest> study_captures(const StudyConfig& study, const std::vector<const TrainingGroup*>& groups) {
  std::vector<io::FileDigest> out;
  std::set<std::string> seen;
  const fs::path root = fs::absolute(study.data_root.empty() ? fs::path(".") : fs::path(study.data_root)).lexically_normal();
  for (const TrainingGroup* g : groups)
    for (const TrainingMotion& m : g->motions)
      for (const io::FileDigest& f : m.files) {
        const fs::path file = fs::absolute(f.path).lexically_normal();
        const fs::path relative = file.lexically_relative(root);
        const bool inside = !relative.empty() && *relative.begin() != "..";
        io::FileDigest d = f;
        d.path = (inside ? relative : file).generic_string();
        if (seen.insert(d.path).second) out.push_back(std::move(d));
      }
  return out;
}

std::string capture_change(const std::vector<io::FileDigest>& recorded, const std::vector<io::FileDigest>& current) {
  std::map<std::string, const io::FileDigest*> now;
  for (const io::FileDigest& f : current) now[f.path] = &f;
  for (const io::FileDigest& f : recorded) {
    const auto it = now.find(f.path);
    if (it == now.end() || it->second->sha256 == f.sha256) continue;
    return f.path + ": changed since the archive's runs were made from it (SHA-256 " + f.sha256.substr(0, 12) +
           "… then, " + it->second->sha256.substr(0, 12) + "… now, " + std::to_string(it->second->bytes) + " bytes)";
  }
  return {};
}

}  // namespace synergy::study
