#include <synergy/core/errors.hpp>

namespace synergy {

ErrorKind error_kind(const std::exception& e) noexcept {
  if (const auto* error = dynamic_cast<const Error*>(&e)) return error->kind();
  return ErrorKind::Internal;
}

ErrorKind error_kind(const std::exception_ptr& p) noexcept {
  if (!p) return ErrorKind::Internal;
  try {
    std::rethrow_exception(p);
  } catch (const std::exception& e) {
    return error_kind(e);
  } catch (...) {
    return ErrorKind::Internal;
  }
}

int exit_code(ErrorKind kind) noexcept {
  switch (kind) {
    case ErrorKind::Input:
      return 2;
    case ErrorKind::Failure:
      return 1;
    case ErrorKind::Internal:
      break;
  }
  return 3;
}

std::string_view error_kind_name(ErrorKind kind) noexcept {
  switch (kind) {
    case ErrorKind::Input:
      return "input";
    case ErrorKind::Failure:
      return "failure";
    case ErrorKind::Internal:
      break;
  }
  return "internal";
}

}  // namespace synergy
