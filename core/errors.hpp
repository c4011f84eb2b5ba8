// The one root of every exception the library throws, and the one mapping from an exception to the
// kind of error it is and to the CLI's exit code (docs/cli.md) and Python's class (docs/python.md):
//   Input    (exit 2, synergy.InputError ⊂ ValueError): the caller's input was wrong — a name, a value,
//            a file, a motion, a study (InputError, io::IoError, ChainError, the CLI's UsageError);
//   Failure  (exit 1, synergy.Failure ⊂ RuntimeError): the command ran on good input and failed — a
//            write that failed (io::WriteError: disk full), a replay that differs, a run lost from the
//            archive, an archive another process is writing, a stop (search::Stopped);
//   Internal (exit 3, synergy.InternalError): a broken invariant inside the library, a bug. Anything
//            that is not a synergy::Error (std::logic_error, a bare std::invalid_argument) is one.
// Throw the class that says the kind; catch Error (or a subclass) and ask error_kind(), never
// re-derive the kind from a ladder of catches.
#pragma once

#include <exception>
#include <stdexcept>
#include <string>
#include <string_view>

namespace synergy {

enum class ErrorKind { Input, Failure, Internal };

/// Root of every project exception; its kind is fixed at construction, so a subclass may say a
/// kind other than its base's (io::WriteError is an io::IoError that is a Failure).
class Error : public std::runtime_error {
 public:
  Error(ErrorKind kind, const std::string& what) : std::runtime_error(what), kind_(kind) {}
  Error(ErrorKind kind, const char* what) : std::runtime_error(what), kind_(kind) {}
  ErrorKind kind() const noexcept { return kind_; }

 private:
  ErrorKind kind_;
};

/// Input that the caller got wrong (a name, a value, a motion, a study): the library's validation
/// error, exit code 2.
class InputError : public Error {
 public:
  explicit InputError(const std::string& what) : Error(ErrorKind::Input, what) {}
  explicit InputError(const char* what) : Error(ErrorKind::Input, what) {}
};

/// The command ran and failed; what() says what failed, in one line. Exit code 1.
class Failure : public Error {
 public:
  explicit Failure(const std::string& what) : Error(ErrorKind::Failure, what) {}
  explicit Failure(const char* what) : Error(ErrorKind::Failure, what) {}
};

/// A broken invariant the library detected (a bug, not the caller's fault). Exit code 3.
class InternalError : public Error {
 public:
  explicit InternalError(const std::string& what) : Error(ErrorKind::Internal, what) {}
  explicit InternalError(const char* what) : Error(ErrorKind::Internal, what) {}
};

/// The kind of `e`: an Error's own kind; anything else escaped the library's checks (Internal).
ErrorKind error_kind(const std::exception& e) noexcept;

/// The kind of the exception in `p`; Internal for one that is no std::exception, or for none.
ErrorKind error_kind(const std::exception_ptr& p) noexcept;

/// The CLI's exit code for `kind`: Input 2, Failure 1, Internal 3 (docs/cli.md).
int exit_code(ErrorKind kind) noexcept;

/// "input", "failure" or "internal".
std::string_view error_kind_name(ErrorKind kind) noexcept;

}  // namespace synergy
