// Reading whole text files with a size cap, and the exception every io reader throws.
// Messages have the form "path:line: problem" (line omitted when it does not apply).
#pragma once

#include <cstddef>
#include <cstdint>
#include <string>
#include <vector>

#include <synergy/core/errors.hpp>

namespace synergy::io {

/// Thrown by every reader and writer; what() names the file, the line where known, and the problem.
/// A file that cannot be read or parsed is bad input (ErrorKind::Input, exit code 2).
class IoError : public Error {
 public:
  explicit IoError(const std::string& what) : Error(ErrorKind::Input, what) {}

 protected:
  /// For subclasses of another kind (WriteError).
  IoError(ErrorKind kind, const std::string& what) : Error(kind, what) {}
};

/// A write that failed on a good input (disk full, an I/O error, a failed fsync or rename): the
/// command ran and failed (ErrorKind::Failure, exit code 1, docs/cli.md) rather than being given
/// bad input.
class WriteError : public IoError {
 public:
  explicit WriteError(const std::string& what) : IoError(ErrorKind::Failure, what) {}
};

/// Formats "path:line: message" (or "path: message" when line ≤ 0).
std::string where(const std::string& path, long line, const std::string& message);

/// Whole file as bytes. Throws IoError when it cannot be read or exceeds max_bytes.
std::string read_text_file(const std::string& path, std::size_t max_bytes = std::size_t{1} << 30);

/// A file a reader read, as the study fingerprint records it (docs/archive.md, "Fingerprints").
struct FileDigest {
  std::string path;    ///< as the reader was given it
  std::string sha256;  ///< of its raw bytes, 64 lowercase hex digits
  std::uint64_t bytes = 0;
};

/// While one is alive, every read_text_file on this thread (every capture reader, the study
/// reader) also records the file's path and SHA-256 here, and in every log alive below it.
/// Study sources are loaded under one, so a study knows the bytes of every capture it read.
class FileDigestLog {
 public:
  FileDigestLog();
  ~FileDigestLog();
  FileDigestLog(const FileDigestLog&) = delete;
  FileDigestLog& operator=(const FileDigestLog&) = delete;
  /// In reading order; a file read twice is listed once (its first read).
  const std::vector<FileDigest>& files() const { return files_; }
  /// Records a read (read_text_file calls it).
  static void record(const std::string& path, const std::string& bytes);

 private:
  FileDigestLog* outer_;
  std::vector<FileDigest> files_;
};

/// Writes `content` to `path` through a temporary file and rename, so readers never see a
/// half-written file. Throws IoError.
void write_text_file_atomic(const std::string& path, const std::string& content);

}  // namespace synergy::io
