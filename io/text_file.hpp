// Reading whole text files with a size cap, and the exception every io reader throws.
// Messages have the form "path:line: problem" (line omitted when it does not apply).
#pragma once

#include <cstddef>
#include <stdexcept>
#include <string>

namespace synergy::io {

/// Thrown by every reader and writer; what() names the file, the line where known, and the problem.
class IoError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

/// A write that failed on a good input (disk full, an I/O error, a failed fsync or rename): the
/// command ran and failed (exit code 1, docs/cli.md) rather than being given bad input.
class WriteError : public IoError {
 public:
  using IoError::IoError;
};

/// Formats "path:line: message" (or "path: message" when line ≤ 0).
std::string where(const std::string& path, long line, const std::string& message);

/// Whole file as bytes. Throws IoError when it cannot be read or exceeds max_bytes.
std::string read_text_file(const std::string& path, std::size_t max_bytes = std::size_t{1} << 30);

/// Writes `content` to `path` through a temporary file and rename, so readers never see a
/// half-written file. Throws IoError.
void write_text_file_atomic(const std::string& path, const std::string& content);

}  // namespace synergy::io
