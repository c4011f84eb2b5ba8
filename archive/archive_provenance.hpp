// Provenance of an archive: which code, on which host, when, from what study (the root
// attributes of docs/archive.md), and the check of an archive's format version.
#pragma once

#include <cstdint>
#include <string>
#include <vector>

#include <synergy/archive/hdf5.hpp>
#include <synergy/io/text_file.hpp>

namespace synergy::archive {

/// Version of the layout written by this code; readers refuse newer major layouts.
inline constexpr int kArchiveFormatVersion = 3;

/// Root attributes of an archive: which code, where, when and from what study.
struct Provenance {
  int format_version = kArchiveFormatVersion;
  std::string program_version;  ///< synergy version ("0.1.0")
  std::string git_commit;       ///< commit of the source tree at build time
  bool git_dirty = false;       ///< the tree had uncommitted changes
  std::string hdf5_version;
  std::string host;
  std::string start_time;       ///< ISO 8601 UTC, "2026-12-13T04:22:39Z"
  std::string end_time;         ///< empty until the study finishes
  std::string study_file;       ///< the study file verbatim
  std::string resolved_config;  ///< the configuration after defaults and overrides
  std::uint64_t master_seed = 0;
  /// A distributed sweep (cluster/): how many ranks ran it and every host, sorted; 0 and empty
  /// otherwise. A resumed study keeps the largest rank count and every host it ever ran on.
  int ranks = 0;
  std::vector<std::string> hosts;
  /// Every capture file the study read, in reading order: its path relative to the study's data
  /// root (absolute when outside it), the SHA-256 of its bytes and its size (group /captures,
  /// docs/archive.md "Fingerprints"). Empty for archives written before fingerprints.
  std::vector<io::FileDigest> captures;
  /// The folder the study's source paths were resolved from and the step of io/data_root.hpp's
  /// order that chose it ("--data-root", "SYNERGY_DATA", "[data] root", …); empty in archives
  /// written before they were recorded, and for a fit (whose files are given one by one).
  std::string data_root;
  std::string data_root_origin;
};

/// Provenance of this build and host, start_time = now.
Provenance current_provenance();
/// Now as ISO 8601 UTC with seconds.
std::string utc_now();
/// This host's CPU model name (/proc/cpuinfo's first "model name"), empty when unknown.
std::string cpu_model();
/// This host's name, with characters outside [A-Za-z0-9.-] replaced by '_' ("unknown" if none).
std::string host_name();

void write_provenance(const h5::Group& root, const Provenance& provenance);
Provenance read_provenance(const h5::Group& root);

/// Throws io::IoError unless `root` carries a format_version this program reads.
void check_format(const h5::Group& root);

}  // namespace synergy::archive
