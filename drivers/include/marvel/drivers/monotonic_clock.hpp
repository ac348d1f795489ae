// The real monotonic clock (CLOCK_MONOTONIC) behind hal::Clock.
#pragma once

#include "marvel/hal/clock.hpp"

namespace marvel::drivers {

/// hal::Clock over CLOCK_MONOTONIC; sleeps with clock_nanosleep(TIMER_ABSTIME), retrying on EINTR.
class MonotonicClock final : public hal::Clock {
 public:
  [[nodiscard]] std::uint64_t now_ns() const noexcept override;
  void sleep_until_ns(std::uint64_t deadline_ns) noexcept override;
};

}  // namespace marvel::drivers
