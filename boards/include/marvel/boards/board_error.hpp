// Errors of loading a board file: what went wrong, where (file, line, column) and which key.
#pragma once

#include <cstdint>
#include <string>
#include <string_view>

namespace marvel::boards {

/// What is wrong with a board file. Stable: tools and tests match on these.
enum class BoardErrorCode : std::uint8_t {
  file_not_found,  ///< `<board>/board.toml` does not exist or cannot be read.
  parse_error,     ///< The file is not valid TOML (line/column from the TOML parser).
  unknown_key,    ///< A key the schema does not know, or one the chosen device kind does not allow.
  wrong_type,     ///< A value of the wrong TOML type (a string where a number belongs, a float
                  ///< where an integer belongs, a value where a table belongs).
  missing_key,    ///< A required key or table is absent (position: the enclosing table).
  out_of_range,   ///< A number (or a string's length) outside the key's documented range.
  invalid_value,  ///< A value of the right type that is not allowed: not one of the listed
                  ///< choices, an unknown device kind or capacity profile, a relative device node.
  inconsistent,   ///< Values that are each valid but contradict each other (image larger than
                  ///< the capacity profile, views x step angle != 360 deg, ...).
};

/// Stable identifier of a code, e.g. "out_of_range".
[[nodiscard]] std::string_view to_string(BoardErrorCode code) noexcept;

/// Human phrase of a code as describe() prints it, e.g. "out of range".
[[nodiscard]] std::string_view phrase(BoardErrorCode code) noexcept;

/// One error of a board file.
struct BoardError {
  BoardErrorCode code = BoardErrorCode::parse_error;
  std::string file;          ///< The board file's path as the caller named it (not made absolute).
  std::uint32_t line = 0;    ///< 1-based; 0 when the error has no position (file_not_found).
  std::uint32_t column = 0;  ///< 1-based; 0 when the error has no position.
  std::string key;           ///< Dotted key, e.g. "rig.focal_length_mm"; empty when none applies.
  std::string message;       ///< What is wrong, e.g. "0 (must be > 0 and <= 100)".

  /// One line in the compiler style:
  /// `boards/x/board.toml:12:1: rig.focal_length_mm: out of range: 0 (must be > 0 and <= 100)`.
  /// Without a position: `boards/x/board.toml: file not found: ...`; without a key the key part
  /// is left out.
  [[nodiscard]] std::string describe() const;
};

}  // namespace marvel::boards
