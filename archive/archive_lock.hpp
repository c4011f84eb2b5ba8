// One writer per archive: ARCHIVE.lock, held with flock(2) by the process that writes ARCHIVE.runs/
// or consolidates ARCHIVE (a sweep, `fit --archive`, `archive merge`). The kernel releases the
// lock when its process ends, however it ends, so a killed sweep never leaves it stuck; the file
// itself stays. On NFS, Linux emulates flock with POSIX byte-range locks (they work across clients
// when the server's lock manager runs); on Lustre, flock needs the client mount option `flock`
// (with `localflock` it only excludes writers on the same node). See docs/archive.md.
#pragma once

#include <string>

namespace synergy::archive {

/// ARCHIVE.lock beside the archive.
std::string lock_file(const std::string& archive_path);

class ArchiveLock {
 public:
  /// Takes the lock without waiting. Throws synergy::Failure when another process holds it, and
  /// io::IoError when the lock file cannot be created.
  explicit ArchiveLock(const std::string& archive_path);
  ~ArchiveLock();
  ArchiveLock(const ArchiveLock&) = delete;
  ArchiveLock& operator=(const ArchiveLock&) = delete;

 private:
  int fd_ = -1;
};

}  // namespace synergy::archive
