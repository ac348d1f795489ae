// Words for configured ranges.
#include "marvel/hal/config/range.hpp"

#include <charconv>

namespace marvel::hal::config {

std::string shortest(double value) {
  char buffer[64];
  const auto result = std::to_chars(buffer, buffer + sizeof buffer, value);
  return std::string(buffer, result.ptr);
}

std::string Range::describe() const {
  std::string lower_text;
  std::string upper_text;
  if (lower_bound != Bound::none) {
    lower_text = lower_bound == Bound::inclusive ? ">= " : "> ";
    lower_text += shortest(lower);
  }
  if (upper_bound != Bound::none) {
    upper_text = upper_bound == Bound::inclusive ? "<= " : "< ";
    upper_text += shortest(upper);
  }
  if (lower_text.empty() && upper_text.empty()) return {};
  std::string out = "must be ";
  out += lower_text.empty() ? upper_text : lower_text;
  if (!lower_text.empty() && !upper_text.empty()) {
    out += " and ";
    out += upper_text;
  }
  return out;
}

}  // namespace marvel::hal::config
