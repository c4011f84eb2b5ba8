// Reading whole text files with a size cap, and the exception every io reader throws.
// Messages have the form "path:line: problem" (line omitted when it does not apply).
// Writes go through a temporary file that cannot be redirected: created with O_EXCL|O_NOFOLLOW
// under an unpredictable name in the output's folder, fsynced, then renamed into place against
// the same folder descriptor (docs/cli.md, "Outputs").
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

/// Opens an input for reading without ever blocking on it: O_RDONLY|O_NONBLOCK|O_NOCTTY, then
/// anything but a regular file is refused ("path: is a FIFO, expected a regular file") and
/// O_NONBLOCK cleared. Returns the descriptor (O_CLOEXEC; the caller closes it). Throws IoError.
int open_input_file(const std::string& path);

/// Whole file as bytes. Throws IoError when it is not a regular file, cannot be read or exceeds
/// max_bytes.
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

/// What a write does when its output exists by the time it is renamed into place.
enum class ExistingOutput {
  kReplace,  ///< replace it (a command's --force; the library's default)
  kRefuse,   ///< keep it and throw IoError: an output that appeared meanwhile is never replaced
};

/// Writes `content` to `path` through a temporary file in the same folder and a rename, so
/// readers never see a half-written file and no planted name (a symlink at the temporary or in
/// its place) redirects the write. The temporary is removed on any failure, and on SIGINT/SIGTERM
/// where the program calls remove_temporaries_in_flight from its signal thread. Throws IoError
/// (refused) or WriteError (the write failed).
void write_text_file_atomic(const std::string& path, const std::string& content,
                            ExistingOutput existing = ExistingOutput::kReplace);

/// Moves the regular file FROM to TO (same filesystem) with the same no-replace rule; used to put
/// files a helper program wrote into a private folder in place. Throws IoError or WriteError.
void move_file_into_place(const std::string& from, const std::string& to, ExistingOutput existing);

/// A private folder (mode 0700, an unpredictable name) inside `parent`, for files a helper program
/// writes before they are moved into place (move_file_into_place). Removed with its content by the
/// destructor and by remove_temporaries_in_flight. Throws WriteError when it cannot be created.
class TemporaryFolder {
 public:
  explicit TemporaryFolder(const std::string& parent);
  ~TemporaryFolder();
  TemporaryFolder(const TemporaryFolder&) = delete;
  TemporaryFolder& operator=(const TemporaryFolder&) = delete;
  const std::string& path() const { return path_; }

 private:
  std::string path_;
};

/// Removes the temporary files (and TemporaryFolders) of writes in progress. Async-signal-unsafe: call it from a thread
/// that waits for signals (sigwait), never from a signal handler.
void remove_temporaries_in_flight() noexcept;

}  // namespace synergy::io
