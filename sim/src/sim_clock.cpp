// Simulated clock.
#include "marvel/sim/sim_clock.hpp"

namespace marvel::sim {

void SimClock::sleep_until_ns(std::uint64_t deadline_ns) noexcept {
  std::uint64_t current = now_ns_.load();
  while (current < deadline_ns && !now_ns_.compare_exchange_weak(current, deadline_ns)) {
  }
}

}  // namespace marvel::sim
