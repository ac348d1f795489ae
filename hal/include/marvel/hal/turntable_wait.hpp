// Blocking helper over the non-blocking Turntable interface.
#pragma once

#include <cstdint>

#include "marvel/hal/clock.hpp"
#include "marvel/hal/function_ref.hpp"
#include "marvel/hal/turntable.hpp"

namespace marvel::hal {

/// Services `turntable` every `poll_period_ns` until it is idle, faulted, or `timeout_ns` has
/// passed on `clock`. Returns success when idle; the fault or Error::timeout otherwise.
/// Bounded: at most timeout_ns / poll_period_ns + 1 service() calls. When `keep_waiting` is
/// given it is called once per poll, after the service; when it returns false the wait ends
/// with Error::cancelled (the turntable is left as it is: stopping it is the caller's choice).
Result<void> wait_until_idle(Turntable& turntable, Clock& clock, std::uint64_t timeout_ns,
                             std::uint64_t poll_period_ns = 1'000'000,
                             FunctionRef<bool()> keep_waiting = {});

}  // namespace marvel::hal
