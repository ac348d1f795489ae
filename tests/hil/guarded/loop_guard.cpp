// The allocation guard over the firmware's acquisition loop (see loop_guard.hpp).
#include "loop_guard.hpp"

namespace marvel::hil {

LoopAllocationGuard::~LoopAllocationGuard() { uninstall(); }

void LoopAllocationGuard::install() noexcept {
  firmware::set_loop_probe({&LoopAllocationGuard::begin, &LoopAllocationGuard::end, this});
  installed_ = true;
}

void LoopAllocationGuard::uninstall() noexcept {
  if (!installed_) return;
  firmware::set_loop_probe({});
  installed_ = false;
  if (scope_) scope_.reset();  // a loop left without its end (not expected)
}

void LoopAllocationGuard::begin(void* self) noexcept {
  auto& guard = *static_cast<LoopAllocationGuard*>(self);
  guard.scope_.emplace(test::Mode::record);  // in place: arming allocates nothing
}

void LoopAllocationGuard::end(void* self, int views) noexcept {
  auto& guard = *static_cast<LoopAllocationGuard*>(self);
  if (!guard.scope_) return;
  const test::AllocReport& report = guard.scope_->finish();
  ++guard.loops_;
  guard.views_ += views;
  guard.allocations_ += report.violation_count();
  if (!report.clean() && !guard.first_violations_) guard.first_violations_ = report;
  guard.scope_.reset();
}

std::string LoopAllocationGuard::summary() const {
  if (loops_ == 0) return "allocation guard: the acquisition loop did not run";
  std::string text = "allocation guard: " + std::to_string(allocations_) +
                     (allocations_ == 1 ? " allocation" : " allocations") +
                     " in the acquisition loop (" + std::to_string(views_) + " views" +
                     (loops_ > 1 ? ", " + std::to_string(loops_) + " loops" : std::string()) + ")";
  if (first_violations_) text += ":\n" + first_violations_->describe();
  return text;
}

}  // namespace marvel::hil
