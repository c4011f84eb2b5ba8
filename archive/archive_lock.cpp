#include <synergy/archive/archive_lock.hpp>

#include <fcntl.h>
#include <sys/file.h>
#include <sys/stat.h>
#include <unistd.h>

#include <cerrno>
#include <cstring>
#include <filesystem>

#include <synergy/core/errors.hpp>
#include <synergy/io/text_file.hpp>

namespace synergy::archive {
namespace fs = std::filesystem;

std::string resolve_archive_path(const std::string& archive_path) {
  fs::path p = archive_path;
  for (int hops = 0;; ++hops) {
    std::error_code ec;
    if (!fs::is_symlink(p, ec)) return p.string();
    if (hops == 40) throw io::IoError(archive_path + ": too many levels of symbolic links");
    const fs::path target = fs::read_symlink(p, ec);
    if (ec) throw io::IoError(archive_path + ": cannot read the symbolic link: " + ec.message());
    p = target.is_absolute() ? target : p.parent_path() / target;
  }
}

std::string lock_file(const std::string& archive_path) {
  const fs::path p = resolve_archive_path(archive_path);
  std::error_code ec;
  const fs::path parent = fs::canonical(p.parent_path().empty() ? fs::path(".") : p.parent_path(), ec);
  return ((ec ? p.parent_path() : parent) / p.filename()).string() + ".lock";
}

namespace {
bool same_file(const struct stat& a, const struct stat& b) { return a.st_dev == b.st_dev && a.st_ino == b.st_ino; }
}  // namespace

ArchiveLock::ArchiveLock(const std::string& archive_path) : archive_(archive_path) {
  // A new archive may name a folder that does not exist yet (out/ in a fresh clone).
  if (const fs::path parent = fs::path(resolve_archive_path(archive_path)).parent_path(); !parent.empty()) {
    std::error_code ec;
    fs::create_directories(parent, ec);
    if (ec) throw io::IoError(parent.string() + ": cannot create the archive's folder: " + ec.message());
  }
  path_ = lock_file(archive_path);
  for (int attempt = 0;; ++attempt) {
    fd_ = ::open(path_.c_str(), O_RDWR | O_CREAT | O_NOFOLLOW | O_CLOEXEC, 0644);
    if (fd_ < 0) throw io::IoError(path_ + ": cannot create the lock file: " + std::strerror(errno));
    if (::flock(fd_, LOCK_EX | LOCK_NB) != 0) {
      const int err = errno;
      ::close(fd_);
      fd_ = -1;
      if (err == EWOULDBLOCK)
        throw Failure(archive_path + ": another process is writing this archive (" + path_ +
                      " is locked); wait for it to finish, or choose another output");
      throw io::IoError(path_ + ": cannot lock: " + std::strerror(err));
    }
    // The holder before us may have removed the file between our open and our flock: then we
    // hold a lock on a file no one else will ever open, and must lock the one at the path.
    struct stat held {}, named {};
    if (::fstat(fd_, &held) == 0 && ::lstat(path_.c_str(), &named) == 0 && same_file(held, named)) return;
    ::close(fd_);
    fd_ = -1;
    if (attempt == 100) throw Failure(path_ + ": the lock file keeps being replaced; is another program removing it?");
  }
}

void ArchiveLock::check() const {
  struct stat held {}, named {};
  if (::fstat(fd_, &held) == 0 && ::lstat(path_.c_str(), &named) == 0 && same_file(held, named)) return;
  throw Failure(archive_ + ": its lock file " + path_ +
                " was removed or replaced while this process wrote the archive, so another writer may have started: "
                "stopping here (the runs committed so far stay; finish with --resume once no other writer runs)");
}

ArchiveLock::~ArchiveLock() {
  if (fd_ < 0) return;
  // Removed while still locked, so no one locks the file between the unlink and the release; a
  // process that opened it before the unlink finds it no longer at the path and tries again.
  struct stat held {}, named {};
  if (::fstat(fd_, &held) == 0 && ::lstat(path_.c_str(), &named) == 0 && same_file(held, named))
    ::unlink(path_.c_str());
  ::close(fd_);
}

}  // namespace synergy::archive
