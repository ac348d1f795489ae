// Vocabulary of the table-driven board-file schema: value types, ranges, and the key reference.
#pragma once

#include <cstdint>
#include <string>
#include <string_view>
#include <vector>

#include "marvel/hal/config/range.hpp"

namespace marvel::boards {

/// TOML type a key takes.
enum class ValueType : std::uint8_t {
  integer,  ///< TOML integer only (a float such as 8.0 is wrong_type).
  number,   ///< TOML integer or float; stored as double. NaN and infinities are out of range.
  string,   ///< Non-empty UTF-8 string (its length is range-checked).
  path,     ///< String naming a file-system path; relative paths are resolved against the
            ///< board directory (see board_config.hpp).
  boolean,  ///< TOML true or false.
};

/// Stable name of a value type, e.g. "integer".
[[nodiscard]] std::string_view to_string(ValueType type) noexcept;

/// Ranges are the configuration readers' one range type (also used by scene and sequence files).
using hal::config::Bound;
using hal::config::closed;
using hal::config::positive_up_to;
using hal::config::Range;

/// One entry of the key reference: everything the schema knows about a key.
struct KeyInfo {
  std::string key{};  ///< Dotted key; kind-specific keys read `devices.camera[v4l2].left`.
  ValueType type = ValueType::number;
  bool required = false;    ///< Required whenever its table (and kind) is present.
  Range range;              ///< On the value (numbers) or the length (strings).
  std::string choices{};    ///< Allowed values, comma-separated; empty when any value in range.
  std::string_view unit{};  ///< Unit of the value in the file, e.g. "in"; empty when none.
  std::string_view doc{};   ///< What the key means and its thesis source.
};

/// Every key of the board-file schema, in the order the loader checks them. Generated from the
/// same tables the loader validates with, so it cannot drift from the loader.
[[nodiscard]] std::vector<KeyInfo> board_schema();

}  // namespace marvel::boards
