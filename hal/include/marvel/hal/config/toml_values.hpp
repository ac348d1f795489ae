// Typed, range-checked reading of TOML values, shared by every TOML file reader (board files,
// scene files, sequence manifests). Each reader keeps its own error type and key paths; these
// functions give it the value or what is wrong with it, in the same words everywhere:
//   wrong type    "expected a number, got a string"
//   out of range  "12.5 (must be >= 0 and <= 10)"
// Include only from .cpp files: it brings in toml++.
#pragma once

#include <toml++/toml.h>
#include <cstddef>
#include <cstdint>
#include <expected>
#include <span>
#include <string>
#include <string_view>
#include <vector>

#include "marvel/hal/config/range.hpp"

namespace marvel::hal::config {

/// What is wrong with a value.
enum class ValueIssue : std::uint8_t {
  wrong_type,     ///< Not the TOML type asked for.
  out_of_range,   ///< Outside its range (numbers, integers, string lengths); NaN, infinities.
  invalid_value,  ///< The right type in range but not one of the allowed values.
};

/// A reader's own error code for an issue: `codes` are its codes for wrong_type, out_of_range and
/// invalid_value, in that order.
template <class Code>
[[nodiscard]] constexpr Code code_for(ValueIssue issue, const Code (&codes)[3]) noexcept {
  return codes[static_cast<std::size_t>(issue)];
}

struct ValueError {
  ValueIssue issue = ValueIssue::wrong_type;
  std::string message;
};

template <class T>
using ValueResult = std::expected<T, ValueError>;

/// "a table", "an integer", "a floating-point number", ... for messages.
[[nodiscard]] std::string_view type_phrase(const toml::node& node) noexcept;

/// An integer or a float, finite and in `range`.
[[nodiscard]] ValueResult<double> number_value(const toml::node& node, const Range& range);
/// An integer (a float such as 8.0 is wrong_type) in `range`.
[[nodiscard]] ValueResult<std::int64_t> integer_value(const toml::node& node, const Range& range);
/// A string whose length in bytes is in `length`; `choices`, when not empty, are the only values.
[[nodiscard]] ValueResult<std::string> string_value(const toml::node& node, const Range& length,
                                                    std::span<const std::string_view> choices = {});
[[nodiscard]] ValueResult<bool> boolean_value(const toml::node& node);
/// A wrong_type error unless the node is a table / an array.
[[nodiscard]] ValueResult<const toml::table*> table_value(const toml::node& node);
[[nodiscard]] ValueResult<const toml::array*> array_value(const toml::node& node);

/// The keys of `table` not in `allowed`, in file order (line, then column).
[[nodiscard]] std::vector<const toml::key*> unknown_keys(const toml::table& table,
                                                         std::span<const std::string_view> allowed);

/// "path.key" ("key" when the path is empty).
[[nodiscard]] std::string dotted(std::string_view path, std::string_view key);
/// "a, b, c".
[[nodiscard]] std::string joined(std::span<const std::string_view> items);
/// `text` in double quotes.
[[nodiscard]] std::string in_quotes(std::string_view text);

}  // namespace marvel::hal::config
