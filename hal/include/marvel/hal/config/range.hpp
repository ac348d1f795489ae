// An interval on a configured number (or a string's length): the one range type of every file
// reader (board files, scene files, sequence manifests) and of the board schema's reference.
#pragma once

#include <cstdint>
#include <string>

namespace marvel::hal::config {

enum class Bound : std::uint8_t { none, inclusive, exclusive };

/// An interval; unbounded sides are `none`. NaN and infinities lie in no range with a bound.
struct Range {
  Bound lower_bound = Bound::none;
  double lower = 0.0;
  Bound upper_bound = Bound::none;
  double upper = 0.0;

  /// Whether `value` lies in the interval. NaN never does.
  [[nodiscard]] constexpr bool contains(double value) const noexcept {
    if (!(value == value)) return false;  // NaN
    if (lower_bound == Bound::inclusive && !(value >= lower)) return false;
    if (lower_bound == Bound::exclusive && !(value > lower)) return false;
    if (upper_bound == Bound::inclusive && !(value <= upper)) return false;
    if (upper_bound == Bound::exclusive && !(value < upper)) return false;
    return true;
  }

  /// The condition in words, e.g. "must be > 0 and <= 100"; "" when unbounded.
  [[nodiscard]] std::string describe() const;
};

/// [lo, hi].
[[nodiscard]] constexpr Range closed(double lo, double hi) noexcept {
  return {Bound::inclusive, lo, Bound::inclusive, hi};
}
/// [lo, hi).
[[nodiscard]] constexpr Range closed_open(double lo, double hi) noexcept {
  return {Bound::inclusive, lo, Bound::exclusive, hi};
}
/// (0, hi]: a positive quantity with an upper plausibility limit.
[[nodiscard]] constexpr Range positive_up_to(double hi) noexcept {
  return {Bound::exclusive, 0.0, Bound::inclusive, hi};
}

/// Shortest text that reads back as `value` ("8", "0.25", "1e+300").
[[nodiscard]] std::string shortest(double value);

}  // namespace marvel::hal::config
