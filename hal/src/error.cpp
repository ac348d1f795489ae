// Names of HAL errors and the blob-name rule of Storage.
#include "marvel/hal/error.hpp"

#include "marvel/hal/storage.hpp"

namespace marvel::hal {

std::string_view to_string(Error error) noexcept {
  switch (error) {
    case Error::not_supported: return "not_supported";
    case Error::invalid_argument: return "invalid_argument";
    case Error::not_ready: return "not_ready";
    case Error::busy: return "busy";
    case Error::timeout: return "timeout";
    case Error::device_not_found: return "device_not_found";
    case Error::io_error: return "io_error";
    case Error::protocol_error: return "protocol_error";
    case Error::corrupt_data: return "corrupt_data";
    case Error::not_found: return "not_found";
    case Error::no_space: return "no_space";
    case Error::fault: return "fault";
    case Error::closed: return "closed";
    case Error::cancelled: return "cancelled";
  }
  return "unknown";
}

bool is_valid_blob_name(std::string_view name) noexcept {
  if (name.empty() || name.size() > 64 || name.front() == '.') return false;
  for (const char c : name) {
    const bool ok = (c >= 'a' && c <= 'z') || (c >= 'A' && c <= 'Z') || (c >= '0' && c <= '9') ||
                    c == '.' || c == '_' || c == '-';
    if (!ok) return false;
  }
  return true;
}

}  // namespace marvel::hal
