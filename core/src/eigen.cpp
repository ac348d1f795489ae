// The Eigen assertion handler hook (default: trap; no I/O in core).
#include "marvel/core/eigen.hpp"

#include <atomic>

namespace marvel::core {
namespace {
std::atomic<EigenAssertHandler> g_handler{nullptr};
}  // namespace

EigenAssertHandler set_eigen_assert_handler(EigenAssertHandler handler) noexcept {
  return g_handler.exchange(handler);
}

void eigen_assert_failed(const char* expression, const char* file, int line) noexcept {
  if (EigenAssertHandler handler = g_handler.load()) {
    handler(expression, file, line);
    return;
  }
  __builtin_trap();
}

}  // namespace marvel::core
