// Typed, range-checked TOML values for the file readers.
#include "marvel/hal/config/toml_values.hpp"

#include <algorithm>
#include <cmath>
#include <tuple>

namespace marvel::hal::config {
namespace {

ValueError error(ValueIssue issue, std::string message) { return {issue, std::move(message)}; }

std::unexpected<ValueError> wrong_type(std::string_view expected, const toml::node& node) {
  std::string message = "expected ";
  message += expected;
  message += ", got ";
  message += type_phrase(node);
  return std::unexpected(error(ValueIssue::wrong_type, std::move(message)));
}

std::unexpected<ValueError> out_of_range(std::string value_text, const Range& range) {
  value_text += " (";
  value_text += range.describe();
  value_text += ')';
  return std::unexpected(error(ValueIssue::out_of_range, std::move(value_text)));
}

/// A float's text marked as a float: 8.0 reads "8.0", not "8".
std::string float_text(double value) {
  std::string text = shortest(value);
  if (text.find_first_of(".eEna") == std::string::npos) text += ".0";
  return text;
}

}  // namespace

std::string_view type_phrase(const toml::node& node) noexcept {
  switch (node.type()) {
    case toml::node_type::table: return "a table";
    case toml::node_type::array: return "an array";
    case toml::node_type::string: return "a string";
    case toml::node_type::integer: return "an integer";
    case toml::node_type::floating_point: return "a floating-point number";
    case toml::node_type::boolean: return "a boolean";
    case toml::node_type::date: return "a date";
    case toml::node_type::time: return "a time";
    case toml::node_type::date_time: return "a date-time";
    case toml::node_type::none: break;
  }
  return "nothing";
}

ValueResult<double> number_value(const toml::node& node, const Range& range) {
  double value = 0.0;
  std::string text;
  if (const auto* i = node.as_integer()) {
    value = static_cast<double>(i->get());
    text = std::to_string(i->get());
  } else if (const auto* f = node.as_floating_point()) {
    value = f->get();
    text = float_text(value);
  } else {
    return wrong_type("a number", node);
  }
  if (!std::isfinite(value)) {
    return std::unexpected(error(ValueIssue::out_of_range, text + " (must be finite)"));
  }
  if (!range.contains(value)) return out_of_range(std::move(text), range);
  return value;
}

ValueResult<std::int64_t> integer_value(const toml::node& node, const Range& range) {
  const auto* i = node.as_integer();
  if (i == nullptr) {
    auto failure = wrong_type("an integer", node);
    if (const auto* f = node.as_floating_point()) {
      failure.error().message += " (" + float_text(f->get()) + ")";
    }
    return failure;
  }
  const std::int64_t value = i->get();
  if (!range.contains(static_cast<double>(value))) {
    return out_of_range(std::to_string(value), range);
  }
  return value;
}

ValueResult<std::string> string_value(const toml::node& node, const Range& length,
                                      std::span<const std::string_view> choices) {
  const auto* s = node.as_string();
  if (s == nullptr) return wrong_type("a string", node);
  const std::string& value = s->get();
  if (!length.contains(static_cast<double>(value.size()))) {
    std::string text = in_quotes(value);
    text += " (length ";
    text += length.describe();
    text += ')';
    return std::unexpected(error(ValueIssue::out_of_range, std::move(text)));
  }
  if (!choices.empty() && std::find(choices.begin(), choices.end(), value) == choices.end()) {
    std::string text = in_quotes(value);
    text += " (expected one of: ";
    text += joined(choices);
    text += ')';
    return std::unexpected(error(ValueIssue::invalid_value, std::move(text)));
  }
  return value;
}

ValueResult<bool> boolean_value(const toml::node& node) {
  const auto* b = node.as_boolean();
  if (b == nullptr) return wrong_type("true or false", node);
  return b->get();
}

ValueResult<const toml::table*> table_value(const toml::node& node) {
  const auto* t = node.as_table();
  if (t == nullptr) return wrong_type("a table", node);
  return t;
}

ValueResult<const toml::array*> array_value(const toml::node& node) {
  const auto* a = node.as_array();
  if (a == nullptr) return wrong_type("an array", node);
  return a;
}

std::vector<const toml::key*> unknown_keys(const toml::table& table,
                                           std::span<const std::string_view> allowed) {
  std::vector<const toml::key*> out;
  for (auto&& [key, value] : table) {
    (void)value;
    if (std::find(allowed.begin(), allowed.end(), key.str()) == allowed.end()) {
      out.push_back(&key);
    }
  }
  std::stable_sort(out.begin(), out.end(), [](const toml::key* a, const toml::key* b) {
    return std::tuple(a->source().begin.line, a->source().begin.column) <
           std::tuple(b->source().begin.line, b->source().begin.column);
  });
  return out;
}

std::string dotted(std::string_view path, std::string_view key) {
  std::string out(path);
  if (!out.empty()) out += '.';
  out += key;
  return out;
}

std::string joined(std::span<const std::string_view> items) {
  std::string out;
  for (const std::string_view item : items) {
    if (!out.empty()) out += ", ";
    out += item;
  }
  return out;
}

std::string in_quotes(std::string_view text) {
  std::string out;
  out.reserve(text.size() + 2);
  out += '"';
  out += text;
  out += '"';
  return out;
}

}  // namespace marvel::hal::config
