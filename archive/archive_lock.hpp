// One writer per archive: a lock file named from the archive's canonical path, held with flock(2)
// by the process that writes ARCHIVE.runs/ or consolidates ARCHIVE (a sweep, `fit --archive`,
// `archive merge`). Every name of the archive (a symlink to it, a path through a symlinked folder)
// leads to the same lock file. After flock the holder checks that the file it locked is still the
// one at the path (else another process removed or replaced it in between, and it tries again),
// and it checks again before every commit (check()), so deleting the lock file while a sweep runs
// stops that sweep instead of admitting a second writer. The holder removes the lock file when it
// lets go; the kernel releases the lock when its process ends, however it ends, so a killed sweep
// never leaves it stuck (its file stays, harmlessly, until the next writer removes it).
// This holds where flock is coherent: local disks, NFS with the lock manager (v3 lockd, or v4),
// Lustre mounted with `-o flock` (with `localflock` it excludes writers on one node only).
#pragma once

#include <string>

namespace synergy::archive {

/// `archive_path` with symlinks in its last component followed (also a link to a file that does
/// not exist yet), so files beside the archive are created beside its target; an ordinary path is
/// returned unchanged. Throws io::IoError for a loop of links.
std::string resolve_archive_path(const std::string& archive_path);

/// The lock file of an archive: its canonical path (the folder made canonical, the name's
/// symlinks followed) with ".lock" appended. Two names of one archive give one lock file.
std::string lock_file(const std::string& archive_path);

class ArchiveLock {
 public:
  /// Takes the lock without waiting (creating the archive's folder when it is missing). Throws
  /// synergy::Failure when another process holds it, and io::IoError when the lock file cannot be
  /// created.
  explicit ArchiveLock(const std::string& archive_path);
  /// Removes the lock file (when it is still the one this lock holds) and lets go.
  ~ArchiveLock();
  ArchiveLock(const ArchiveLock&) = delete;
  ArchiveLock& operator=(const ArchiveLock&) = delete;

  /// Throws synergy::Failure when the lock file was removed or replaced since it was taken: then
  /// another process may be writing the archive, and this one must stop.
  void check() const;
  const std::string& path() const { return path_; }

 private:
  std::string archive_, path_;
  int fd_ = -1;
};

}  // namespace synergy::archive
