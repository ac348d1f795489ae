// Scoped timing of a pipeline stage on the monotonic clock into the core's perf counters.
#pragma once

#include <cstdint>

#include "marvel/core/perf.hpp"
#include "marvel/hal/clock.hpp"

namespace marvel::hal {

/// Records the time between construction and destruction as one sample of `stage`.
/// Allocation-free; safe on the real-time path.
class StageTimer {
 public:
  StageTimer(core::PerfCounters& counters, core::Stage stage, const Clock& clock) noexcept
      : counters_(counters), clock_(clock), stage_(stage), start_ns_(clock.now_ns()) {}
  ~StageTimer() {
    const std::uint64_t now = clock_.now_ns();
    counters_.record(stage_, now >= start_ns_ ? now - start_ns_ : 0);
  }
  StageTimer(const StageTimer&) = delete;
  StageTimer& operator=(const StageTimer&) = delete;

 private:
  core::PerfCounters& counters_;
  const Clock& clock_;
  core::Stage stage_;
  std::uint64_t start_ns_;
};

}  // namespace marvel::hal
