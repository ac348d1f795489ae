// Names of image I/O error codes and the one-line error description.
#include "marvel/imageio/error.hpp"

namespace marvel::imageio {

std::string_view to_string(ImageIoErrorCode code) noexcept {
  switch (code) {
    case ImageIoErrorCode::open_failed: return "open_failed";
    case ImageIoErrorCode::bad_magic: return "bad_magic";
    case ImageIoErrorCode::bad_header: return "bad_header";
    case ImageIoErrorCode::truncated: return "truncated";
    case ImageIoErrorCode::too_large: return "too_large";
    case ImageIoErrorCode::unsupported: return "unsupported";
    case ImageIoErrorCode::corrupt: return "corrupt";
    case ImageIoErrorCode::invalid_argument: return "invalid_argument";
    case ImageIoErrorCode::write_failed: return "write_failed";
    case ImageIoErrorCode::size_mismatch: return "size_mismatch";
  }
  return "unknown";
}

std::string ImageIoError::describe() const {
  std::string text = path.empty() ? std::string("<unnamed>") : path;
  text += ": ";
  text += to_string(code);
  text += ": ";
  text += message;
  return text;
}

}  // namespace marvel::imageio
