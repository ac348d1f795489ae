// Names of core errors.
#include "marvel/core/error.hpp"

namespace marvel::core {

std::string_view to_string(Error error) noexcept {
  switch (error) {
    case Error::invalid_argument: return "invalid_argument";
    case Error::size_mismatch: return "size_mismatch";
    case Error::capacity_exceeded: return "capacity_exceeded";
    case Error::empty_input: return "empty_input";
    case Error::not_found: return "not_found";
    case Error::numeric_failure: return "numeric_failure";
    case Error::not_converged: return "not_converged";
  }
  return "unknown";
}

}  // namespace marvel::core
