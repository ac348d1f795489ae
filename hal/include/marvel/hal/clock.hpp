// HAL interface: the monotonic clock every timeout and perf counter is measured on.
#pragma once

#include <cstdint>

namespace marvel::hal {

/// A monotonic clock. Contract: now_ns() never decreases, starts at an arbitrary origin, counts
/// nanoseconds; it is unaffected by wall-clock changes. Thread-safe.
class Clock {
 public:
  virtual ~Clock() = default;

  /// Current time in nanoseconds since the clock's origin.
  [[nodiscard]] virtual std::uint64_t now_ns() const noexcept = 0;

  /// Blocks until now_ns() >= deadline_ns (returns at once if already past). A simulated clock
  /// advances its time to the deadline instead of blocking.
  virtual void sleep_until_ns(std::uint64_t deadline_ns) noexcept = 0;
};

}  // namespace marvel::hal
