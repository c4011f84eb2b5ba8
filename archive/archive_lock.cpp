#include <synergy/archive/archive_lock.hpp>

#include <fcntl.h>
#include <sys/file.h>
#include <unistd.h>

#include <cerrno>
#include <cstring>
#include <filesystem>

#include <synergy/core/errors.hpp>
#include <synergy/io/text_file.hpp>

namespace synergy::archive {

std::string lock_file(const std::string& archive_path) { return archive_path + ".lock"; }

ArchiveLock::ArchiveLock(const std::string& archive_path) {
  const std::string path = lock_file(archive_path);
  // A new archive may name a folder that does not exist yet (out/ in a fresh clone).
  if (const std::filesystem::path parent = std::filesystem::path(archive_path).parent_path(); !parent.empty()) {
    std::error_code ec;
    std::filesystem::create_directories(parent, ec);
    if (ec) throw io::IoError(parent.string() + ": cannot create the archive's folder: " + ec.message());
  }
  fd_ = ::open(path.c_str(), O_RDWR | O_CREAT | O_CLOEXEC, 0644);
  if (fd_ < 0) throw io::IoError(path + ": cannot create the lock file: " + std::strerror(errno));
  if (::flock(fd_, LOCK_EX | LOCK_NB) != 0) {
    const int err = errno;
    ::close(fd_);
    fd_ = -1;
    if (err == EWOULDBLOCK)
      throw Failure(archive_path + ": another process is writing this archive (" + path +
                    " is locked); wait for it to finish, or choose another output");
    throw io::IoError(path + ": cannot lock: " + std::strerror(err));
  }
}

ArchiveLock::~ArchiveLock() {
  if (fd_ >= 0) ::close(fd_);  // releases the lock
}

}  // namespace synergy::archive
