#include <synergy/io/text_file.hpp>

#include <cerrno>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <system_error>

#include <synergy/io/sha256.hpp>

#include <fcntl.h>
#include <unistd.h>

namespace synergy::io {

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

std::string read_text_file(const std::string& path, std::size_t max_bytes) {
  std::error_code ec;
  if (std::filesystem::is_directory(path, ec)) throw IoError(where(path, 0, "is a directory, expected a file"));
  std::ifstream in(path, std::ios::binary);
  if (!in) throw IoError(where(path, 0, std::string("cannot open: ") + std::strerror(errno)));
  in.seekg(0, std::ios::end);
  const std::streamoff size = in.tellg();
  if (size < 0) throw IoError(where(path, 0, "cannot determine file size"));
  if (static_cast<std::size_t>(size) > max_bytes)
    throw IoError(where(path, 0, "file of " + std::to_string(size) + " bytes exceeds the limit of " +
                                     std::to_string(max_bytes)));
  std::string data(static_cast<std::size_t>(size), '\0');
  in.seekg(0);
  in.read(data.data(), size);
  if (!in) throw IoError(where(path, 0, "read failed"));
  FileDigestLog::record(path, data);
  return data;
}

void write_text_file_atomic(const std::string& path, const std::string& content) {
  const std::string tmp = path + ".tmp." + std::to_string(::getpid());
  const int fd = ::open(tmp.c_str(), O_WRONLY | O_CREAT | O_TRUNC | O_CLOEXEC, 0644);
  if (fd < 0) throw IoError(where(path, 0, std::string("cannot create: ") + std::strerror(errno)));
  size_t done = 0;
  while (done < content.size()) {
    const ssize_t w = ::write(fd, content.data() + done, content.size() - done);
    if (w < 0) {
      if (errno == EINTR) continue;
      const int e = errno;
      ::close(fd);
      ::unlink(tmp.c_str());
      throw WriteError(where(path, 0, std::string("write failed: ") + std::strerror(e)));
    }
    done += static_cast<size_t>(w);
  }
  if (::fsync(fd) != 0 || ::close(fd) != 0) {
    const int e = errno;
    ::unlink(tmp.c_str());
    throw WriteError(where(path, 0, std::string("fsync/close failed: ") + std::strerror(e)));
  }
  if (std::rename(tmp.c_str(), path.c_str()) != 0) {
    const int e = errno;
    ::unlink(tmp.c_str());
    throw WriteError(where(path, 0, std::string("rename failed: ") + std::strerror(e)));
  }
}

}  // namespace synergy::io
