// The allocation guard over the firmware's acquisition loop: a LoopProbe that arms the thread.
#pragma once

#include <cstddef>
#include <optional>
#include <string>

#include "acquisition.hpp"
#include "alloc_guard.hpp"

namespace marvel::hil {

/// Installed as the firmware's loop probe (firmware::set_loop_probe), it arms a
/// test::NoAllocationScope on the thread running the acquisition when the view loop starts
/// (after the devices were opened, the turntable homed and the camera started) and finishes it
/// when the loop ends, before the firmware composes any error text. Loops of several
/// acquisitions add up. Not copyable: the probe points at it.
class LoopAllocationGuard {
 public:
  LoopAllocationGuard() = default;
  ~LoopAllocationGuard();
  LoopAllocationGuard(const LoopAllocationGuard&) = delete;
  LoopAllocationGuard& operator=(const LoopAllocationGuard&) = delete;

  /// Makes this guard the firmware's loop probe; uninstall() restores the no-op probe.
  void install() noexcept;
  void uninstall() noexcept;

  /// Loops guarded so far, views they acquired, and allocations made inside them.
  [[nodiscard]] int loops() const noexcept { return loops_; }
  [[nodiscard]] int views() const noexcept { return views_; }
  [[nodiscard]] std::size_t allocations() const noexcept { return allocations_; }
  /// A loop ran and allocated nothing.
  [[nodiscard]] bool clean() const noexcept { return loops_ > 0 && allocations_ == 0; }
  /// One line for the log: "allocation guard: 0 allocations in the acquisition loop (8
  /// views)"; with violations also the first loop's allocations with their stacks; "allocation
  /// guard: the acquisition loop did not run" when none started. Allocates: after the loop.
  [[nodiscard]] std::string summary() const;

 private:
  static void begin(void* self) noexcept;
  static void end(void* self, int views) noexcept;

  std::optional<test::NoAllocationScope> scope_;
  std::optional<test::AllocReport> first_violations_;  ///< Report of the first unclean loop.
  int loops_ = 0;
  int views_ = 0;
  std::size_t allocations_ = 0;
  bool installed_ = false;
};

}  // namespace marvel::hil
