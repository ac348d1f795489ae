// FNV-1a (64 bit): the fingerprints the benchmarks print to show that a change keeps the output
// bytes (the same input must give the same fingerprint before and after).
#pragma once

#include <cstddef>
#include <cstdint>
#include <type_traits>

namespace marvel::test {

struct Fnv1a {
  std::uint64_t h = 14695981039346656037ull;  // the 64-bit offset basis

  void bytes(const void* data, std::size_t n) {
    const auto* b = static_cast<const unsigned char*>(data);
    for (std::size_t i = 0; i < n; ++i) h = (h ^ b[i]) * 1099511628211ull;
  }
  /// The bytes of one value: a scalar, or a struct without padding (add fields one by one
  /// otherwise, so the padding's indeterminate bytes stay out).
  template <class T>
  void add(const T& v) {
    static_assert(std::is_trivially_copyable_v<T>, "a value, copied as bytes");
    bytes(&v, sizeof v);
  }
};

}  // namespace marvel::test
