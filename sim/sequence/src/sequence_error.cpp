// Names of the sequence error codes and the error's one-line description.
#include "marvel/sim/sequence/sequence_error.hpp"

namespace marvel::sim {

std::string_view to_string(SequenceErrorCode code) noexcept {
  switch (code) {
    case SequenceErrorCode::manifest_not_found: return "manifest_not_found";
    case SequenceErrorCode::parse_error: return "parse_error";
    case SequenceErrorCode::unsupported_version: return "unsupported_version";
    case SequenceErrorCode::unknown_key: return "unknown_key";
    case SequenceErrorCode::wrong_type: return "wrong_type";
    case SequenceErrorCode::missing_key: return "missing_key";
    case SequenceErrorCode::out_of_range: return "out_of_range";
    case SequenceErrorCode::invalid_value: return "invalid_value";
    case SequenceErrorCode::view_count_mismatch: return "view_count_mismatch";
    case SequenceErrorCode::duplicate_index: return "duplicate_index";
    case SequenceErrorCode::missing_file: return "missing_file";
    case SequenceErrorCode::bad_image: return "bad_image";
    case SequenceErrorCode::inconsistent: return "inconsistent";
    case SequenceErrorCode::invalid_argument: return "invalid_argument";
    case SequenceErrorCode::already_exists: return "already_exists";
    case SequenceErrorCode::io_error: return "io_error";
  }
  return "?";
}

std::string SequenceError::describe() const {
  std::string out = file;
  if (line > 0) {
    out += ':' + std::to_string(line);
    if (column > 0) out += ':' + std::to_string(column);
  }
  out += ": ";
  if (!key.empty()) out += key + ": ";
  out += to_string(code);
  if (!message.empty()) out += ": " + message;
  return out;
}

}  // namespace marvel::sim
