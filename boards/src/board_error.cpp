// Names of board error codes and the one-line description of a board error.
#include "marvel/boards/board_error.hpp"

namespace marvel::boards {

std::string_view to_string(BoardErrorCode code) noexcept {
  switch (code) {
    case BoardErrorCode::file_not_found: return "file_not_found";
    case BoardErrorCode::parse_error: return "parse_error";
    case BoardErrorCode::unknown_key: return "unknown_key";
    case BoardErrorCode::wrong_type: return "wrong_type";
    case BoardErrorCode::missing_key: return "missing_key";
    case BoardErrorCode::out_of_range: return "out_of_range";
    case BoardErrorCode::invalid_value: return "invalid_value";
    case BoardErrorCode::inconsistent: return "inconsistent";
  }
  return "unknown";
}

std::string_view phrase(BoardErrorCode code) noexcept {
  switch (code) {
    case BoardErrorCode::file_not_found: return "file not found";
    case BoardErrorCode::parse_error: return "parse error";
    case BoardErrorCode::unknown_key: return "unknown key";
    case BoardErrorCode::wrong_type: return "wrong type";
    case BoardErrorCode::missing_key: return "missing key";
    case BoardErrorCode::out_of_range: return "out of range";
    case BoardErrorCode::invalid_value: return "invalid value";
    case BoardErrorCode::inconsistent: return "inconsistent";
  }
  return "unknown error";
}

std::string BoardError::describe() const {
  std::string out = file;
  if (line != 0) {
    out += ':';
    out += std::to_string(line);
    out += ':';
    out += std::to_string(column == 0 ? 1 : column);
  }
  out += ": ";
  if (!key.empty()) {
    out += key;
    out += ": ";
  }
  out += phrase(code);
  if (!message.empty()) {
    out += ": ";
    out += message;
  }
  return out;
}

}  // namespace marvel::boards
