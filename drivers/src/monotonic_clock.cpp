// CLOCK_MONOTONIC clock.
#include "marvel/drivers/monotonic_clock.hpp"

#include <cerrno>
#include <ctime>

namespace marvel::drivers {

std::uint64_t MonotonicClock::now_ns() const noexcept {
  timespec ts{};
  // CLOCK_MONOTONIC cannot fail on Linux with a valid pointer; a zero time is the fallback.
  if (clock_gettime(CLOCK_MONOTONIC, &ts) != 0) return 0;
  return static_cast<std::uint64_t>(ts.tv_sec) * 1'000'000'000ULL +
         static_cast<std::uint64_t>(ts.tv_nsec);
}

void MonotonicClock::sleep_until_ns(std::uint64_t deadline_ns) noexcept {
  timespec ts{};
  ts.tv_sec = static_cast<time_t>(deadline_ns / 1'000'000'000ULL);
  ts.tv_nsec = static_cast<long>(deadline_ns % 1'000'000'000ULL);
  while (clock_nanosleep(CLOCK_MONOTONIC, TIMER_ABSTIME, &ts, nullptr) == EINTR) {
  }
}

}  // namespace marvel::drivers
