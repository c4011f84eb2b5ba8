#include <synergy/io/text_file.hpp>

#include <cerrno>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <mutex>
#include <utility>
#include <vector>

#include <synergy/io/sha256.hpp>

#include <fcntl.h>
#include <sys/random.h>
#include <sys/stat.h>
#include <sys/syscall.h>
#include <time.h>
#include <unistd.h>

#ifndef RENAME_NOREPLACE
#define RENAME_NOREPLACE (1 << 0)
#endif

namespace synergy::io {

namespace {

/// A descriptor closed on every path out.
class Fd {
 public:
  explicit Fd(int fd = -1) : fd_(fd) {}
  ~Fd() {
    if (fd_ >= 0) ::close(fd_);
  }
  Fd(Fd&& o) noexcept : fd_(o.release()) {}
  Fd& operator=(Fd&& o) noexcept {
    if (this != &o) {
      if (fd_ >= 0) ::close(fd_);
      fd_ = o.release();
    }
    return *this;
  }
  int get() const { return fd_; }
  int release() { return std::exchange(fd_, -1); }

 private:
  int fd_;
};

std::string error_text(int e) { return std::strerror(e); }

const char* file_type(mode_t mode) {
  if (S_ISFIFO(mode)) return "a FIFO";
  if (S_ISDIR(mode)) return "a directory";
  if (S_ISCHR(mode)) return "a character device";
  if (S_ISBLK(mode)) return "a block device";
  if (S_ISSOCK(mode)) return "a socket";
  return "not a regular file";
}

/// Temporaries of writes in progress, (folder descriptor, name), for remove_temporaries_in_flight.
std::mutex in_flight_mutex;
std::vector<std::pair<int, std::string>> in_flight;
std::vector<std::string> folders_in_flight;

/// A temporary registered for removal on a signal while it exists.
class InFlight {
 public:
  InFlight(int dirfd, std::string name) : dirfd_(dirfd), name_(std::move(name)) {
    const std::lock_guard<std::mutex> lock(in_flight_mutex);
    in_flight.emplace_back(dirfd_, name_);
  }
  ~InFlight() {
    const std::lock_guard<std::mutex> lock(in_flight_mutex);
    for (auto it = in_flight.begin(); it != in_flight.end(); ++it)
      if (it->first == dirfd_ && it->second == name_) {
        in_flight.erase(it);
        break;
      }
  }
  InFlight(const InFlight&) = delete;
  InFlight& operator=(const InFlight&) = delete;

 private:
  int dirfd_;
  std::string name_;
};

/// 16 hex digits nobody can guess (getrandom; the clock and pid where it is unavailable).
std::string unpredictable_suffix() {
  unsigned long long v = 0;
  if (::getrandom(&v, sizeof v, GRND_NONBLOCK) != static_cast<ssize_t>(sizeof v)) {
    timespec t{};
    ::clock_gettime(CLOCK_MONOTONIC, &t);
    v = (static_cast<unsigned long long>(t.tv_nsec) << 20) ^ static_cast<unsigned long long>(t.tv_sec) ^
        (static_cast<unsigned long long>(::getpid()) << 40);
  }
  char buf[17];
  std::snprintf(buf, sizeof buf, "%016llx", v);
  return buf;
}

/// The output's folder, opened so that every later step names files relative to it.
Fd open_folder(const std::string& path) {
  std::filesystem::path folder = std::filesystem::path(path).parent_path();
  if (folder.empty()) folder = ".";
  Fd dir(::open(folder.c_str(), O_RDONLY | O_DIRECTORY | O_CLOEXEC));
  if (dir.get() < 0) {
    const int e = errno;
    throw IoError(where(path, 0, "cannot open its folder " + folder.string() + ": " + error_text(e)));
  }
  return dir;
}

std::string leaf(const std::string& path) {
  const std::string name = std::filesystem::path(path).filename().string();
  if (name.empty() || name == "." || name == "..") throw IoError(where(path, 0, "names a folder, expected a file"));
  return name;
}

/// renameat2(RENAME_NOREPLACE) where the kernel and filesystem have it, else link + unlink (which
/// never replaces either); plain renameat when replacing is allowed.
int rename_in(int dirfd, const std::string& from, const std::string& to, ExistingOutput existing) {
  if (existing == ExistingOutput::kReplace) return ::renameat(dirfd, from.c_str(), dirfd, to.c_str());
  if (::syscall(SYS_renameat2, dirfd, from.c_str(), dirfd, to.c_str(), RENAME_NOREPLACE) == 0) return 0;
  if (errno != EINVAL && errno != ENOSYS) return -1;
  if (::linkat(dirfd, from.c_str(), dirfd, to.c_str(), 0) != 0) return -1;
  ::unlinkat(dirfd, from.c_str(), 0);
  return 0;
}

void write_all(int fd, const std::string& content, const std::string& path) {
  std::size_t done = 0;
  while (done < content.size()) {
    const ssize_t w = ::write(fd, content.data() + done, content.size() - done);
    if (w < 0) {
      if (errno == EINTR) continue;
      throw WriteError(where(path, 0, "write failed: " + error_text(errno)));
    }
    done += static_cast<std::size_t>(w);
  }
}

}  // namespace

std::string where(const std::string& path, long line, const std::string& message) {
  return line > 0 ? path + ":" + std::to_string(line) + ": " + message : path + ": " + message;
}

namespace {
thread_local FileDigestLog* active_log = nullptr;
}

FileDigestLog::FileDigestLog() : outer_(active_log) { active_log = this; }
FileDigestLog::~FileDigestLog() { active_log = outer_; }

void FileDigestLog::record(const std::string& path, const std::string& bytes) {
  if (!active_log) return;
  const std::string digest = sha256_hex(bytes);
  for (FileDigestLog* log = active_log; log; log = log->outer_) {
    bool seen = false;
    for (const FileDigest& f : log->files_) seen = seen || f.path == path;
    if (!seen) log->files_.push_back({path, digest, bytes.size()});
  }
}

int open_input_file(const std::string& path) {
  Fd fd(::open(path.c_str(), O_RDONLY | O_NONBLOCK | O_NOCTTY | O_CLOEXEC));
  if (fd.get() < 0) {
    const int e = errno;
    throw IoError(where(path, 0, "cannot open: " + error_text(e)));
  }
  struct stat st {};
  if (::fstat(fd.get(), &st) != 0) throw IoError(where(path, 0, "cannot stat: " + error_text(errno)));
  if (!S_ISREG(st.st_mode))
    throw IoError(where(path, 0, std::string("is ") + file_type(st.st_mode) + ", expected a regular file"));
  const int flags = ::fcntl(fd.get(), F_GETFL);
  if (flags < 0 || ::fcntl(fd.get(), F_SETFL, flags & ~O_NONBLOCK) != 0)
    throw IoError(where(path, 0, "cannot clear O_NONBLOCK: " + error_text(errno)));
  return fd.release();
}

std::string read_text_file(const std::string& path, std::size_t max_bytes) {
  const Fd fd(open_input_file(path));
  struct stat st {};
  if (::fstat(fd.get(), &st) != 0) throw IoError(where(path, 0, "cannot determine file size"));
  const auto size = static_cast<std::size_t>(st.st_size);
  if (size > max_bytes)
    throw IoError(where(path, 0, "file of " + std::to_string(size) + " bytes exceeds the limit of " +
                                     std::to_string(max_bytes)));
  std::string data(size, '\0');
  std::size_t done = 0;
  while (done < size) {
    const ssize_t n = ::read(fd.get(), data.data() + done, size - done);
    if (n < 0 && errno == EINTR) continue;
    if (n < 0) throw IoError(where(path, 0, "read failed: " + error_text(errno)));
    if (n == 0) break;  // shrank meanwhile
    done += static_cast<std::size_t>(n);
  }
  data.resize(done);
  FileDigestLog::record(path, data);
  return data;
}

void write_text_file_atomic(const std::string& path, const std::string& content, ExistingOutput existing) {
  const std::string name = leaf(path);
  const Fd dir = open_folder(path);
  std::string tmp;
  Fd fd;
  for (int attempt = 0; fd.get() < 0; ++attempt) {
    tmp = "." + name + ".tmp-" + unpredictable_suffix();
    fd = Fd(::openat(dir.get(), tmp.c_str(), O_WRONLY | O_CREAT | O_EXCL | O_NOFOLLOW | O_CLOEXEC, 0644));
    if (fd.get() < 0 && (errno != EEXIST || attempt >= 100)) {
      const int e = errno;
      throw IoError(where(path, 0, "cannot create a temporary file: " + error_text(e)));
    }
  }
  const InFlight registered(dir.get(), tmp);
  try {
    write_all(fd.get(), content, path);
    if (::fsync(fd.get()) != 0) throw WriteError(where(path, 0, "fsync failed: " + error_text(errno)));
    if (::close(fd.release()) != 0) throw WriteError(where(path, 0, "close failed: " + error_text(errno)));
    if (rename_in(dir.get(), tmp, name, existing) != 0) {
      const int e = errno;
      if (e == EEXIST)
        throw IoError(where(path, 0, "appeared while it was written; not replaced (choose another output)"));
      if (e == EISDIR || e == ENOTEMPTY) throw IoError(where(path, 0, "is a folder, expected a file"));
      throw WriteError(where(path, 0, "rename failed: " + error_text(e)));
    }
  } catch (...) {
    ::unlinkat(dir.get(), tmp.c_str(), 0);
    throw;
  }
  // The folder's entry is durable too (best effort: some filesystems refuse fsync on folders).
  ::fsync(dir.get());
}

void move_file_into_place(const std::string& from, const std::string& to, ExistingOutput existing) {
  const std::string name = leaf(to);
  const Fd dir = open_folder(to);
  struct stat st {};
  if (::lstat(from.c_str(), &st) != 0 || !S_ISREG(st.st_mode)) throw IoError(where(from, 0, "not a regular file"));
  // Same rule as a write: FROM is renamed within the target's folder only when it lies there;
  // otherwise it is renamed across folders with the same no-replace flag.
  const Fd src = open_folder(from);
  const std::string from_name = leaf(from);
  int rc = 0;
  if (existing == ExistingOutput::kReplace) {
    rc = ::renameat(src.get(), from_name.c_str(), dir.get(), name.c_str());
  } else {
    rc = static_cast<int>(
        ::syscall(SYS_renameat2, src.get(), from_name.c_str(), dir.get(), name.c_str(), RENAME_NOREPLACE));
    if (rc != 0 && (errno == EINVAL || errno == ENOSYS)) {
      rc = ::linkat(src.get(), from_name.c_str(), dir.get(), name.c_str(), 0);
      if (rc == 0) ::unlinkat(src.get(), from_name.c_str(), 0);
    }
  }
  if (rc != 0) {
    const int e = errno;
    if (e == EEXIST) throw IoError(where(to, 0, "exists already; not replaced (pass --force to replace it)"));
    throw WriteError(where(to, 0, "rename failed: " + error_text(e)));
  }
  ::fsync(dir.get());
}

TemporaryFolder::TemporaryFolder(const std::string& parent) {
  std::string name = (std::filesystem::path(parent) / ".synergy-tmp-XXXXXX").string();
  if (!::mkdtemp(name.data())) throw WriteError(where(parent, 0, "cannot create a folder there: " + error_text(errno)));
  path_ = name;
  const std::lock_guard<std::mutex> lock(in_flight_mutex);
  folders_in_flight.push_back(path_);
}

TemporaryFolder::~TemporaryFolder() {
  {
    const std::lock_guard<std::mutex> lock(in_flight_mutex);
    std::erase(folders_in_flight, path_);
  }
  std::error_code ec;
  std::filesystem::remove_all(path_, ec);
}

void remove_temporaries_in_flight() noexcept {
  const std::lock_guard<std::mutex> lock(in_flight_mutex);
  for (const auto& [dirfd, name] : in_flight) ::unlinkat(dirfd, name.c_str(), 0);
  in_flight.clear();
  for (const std::string& folder : folders_in_flight) {
    std::error_code ec;
    std::filesystem::remove_all(folder, ec);
  }
  folders_in_flight.clear();
}

}  // namespace synergy::io
