// Blocking wait over the non-blocking turntable interface.
#include "marvel/hal/turntable_wait.hpp"

namespace marvel::hal {

Result<void> wait_until_idle(Turntable& turntable, Clock& clock, std::uint64_t timeout_ns,
                             std::uint64_t poll_period_ns, FunctionRef<bool()> keep_waiting) {
  if (poll_period_ns == 0) return std::unexpected(Error::invalid_argument);
  const std::uint64_t start = clock.now_ns();
  const std::uint64_t max_polls = timeout_ns / poll_period_ns + 1;
  for (std::uint64_t i = 0; i <= max_polls; ++i) {
    const std::uint64_t now = clock.now_ns();
    if (auto serviced = turntable.service(now); !serviced) return serviced;
    const TurntableStatus status = turntable.status();
    if (status.state == TurntableState::idle) return {};
    if (status.state == TurntableState::fault) return std::unexpected(status.last_fault);
    if (status.state == TurntableState::unhomed) return std::unexpected(Error::not_ready);
    if (keep_waiting && !keep_waiting()) return std::unexpected(Error::cancelled);
    if (now - start >= timeout_ns) break;
    clock.sleep_until_ns(now + poll_period_ns);
  }
  return std::unexpected(Error::timeout);
}

}  // namespace marvel::hal
