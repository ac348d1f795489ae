// A simulated monotonic clock: time moves only when advanced or slept on.
#pragma once

#include <atomic>
#include <cstdint>

#include "marvel/hal/clock.hpp"

namespace marvel::sim {

/// hal::Clock whose time starts at `start_ns` and advances by advance_ns() or sleep_until_ns()
/// (which jumps to the deadline without blocking). Deterministic; thread-safe.
class SimClock final : public hal::Clock {
 public:
  explicit SimClock(std::uint64_t start_ns = 0) noexcept : now_ns_(start_ns) {}

  [[nodiscard]] std::uint64_t now_ns() const noexcept override { return now_ns_.load(); }
  void sleep_until_ns(std::uint64_t deadline_ns) noexcept override;

  /// Moves time forward by `delta_ns`.
  void advance_ns(std::uint64_t delta_ns) noexcept { now_ns_.fetch_add(delta_ns); }

 private:
  std::atomic<std::uint64_t> now_ns_;
};

}  // namespace marvel::sim
