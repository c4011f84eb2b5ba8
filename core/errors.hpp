// The error kinds every command maps to an exit code (docs/cli.md): bad input is the library's
// typed errors from readers and validation (io::IoError, ChainError, the CLI's UsageError: exit 2);
// Failure is a command that ran and failed (a replay that differs, a run lost from the archive, an
// archive another process is writing: exit 1); anything else that escapes is a broken invariant
// inside the library, an internal error (exit 3).
#pragma once

#include <stdexcept>

namespace synergy {

/// Input that the caller got wrong (a name, a value, a motion, a study): the library's validation
/// error, exit code 2. A std::invalid_argument that is not an InputError is a library bug.
class InputError : public std::invalid_argument {
 public:
  using std::invalid_argument::invalid_argument;
};

/// The command ran and failed; what() says what failed, in one line.
class Failure : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

}  // namespace synergy
