// The one way the project includes Eigen: fixed-size use, with heap checks routed to a handler.
#pragma once

// EIGEN_RUNTIME_NO_MALLOC is a public compile definition of marvel_core, so every translation
// unit that sees Eigen agrees on it. eigen_assert is routed to a handler so that the runtime
// no-malloc check also works in release builds (where assert() is compiled out).
#ifndef EIGEN_RUNTIME_NO_MALLOC
#error "EIGEN_RUNTIME_NO_MALLOC must be defined (it is a public definition of marvel_core)"
#endif

namespace marvel::core {

/// Called on a failed Eigen assertion, including a heap allocation while
/// Eigen::internal::set_is_malloc_allowed(false) is in force. Must not return unless the
/// failure is safe to continue from (the allocation guard records and continues).
using EigenAssertHandler = void (*)(const char* expression, const char* file, int line);

/// Installs a handler; nullptr restores the default, which traps. Returns the previous one.
EigenAssertHandler set_eigen_assert_handler(EigenAssertHandler handler) noexcept;

/// Invokes the installed handler (used by the eigen_assert macro below).
void eigen_assert_failed(const char* expression, const char* file, int line) noexcept;

}  // namespace marvel::core

#define eigen_assert(x) \
  ((x) ? static_cast<void>(0) : ::marvel::core::eigen_assert_failed(#x, __FILE__, __LINE__))

#include <Eigen/Core>
#include <Eigen/Geometry>
#include <Eigen/LU>
