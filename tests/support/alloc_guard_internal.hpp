// Entry points from the allocation hooks into the guard's recorder (not for test code).
#pragma once

#include <cstddef>

#include "alloc_guard.hpp"

namespace marvel::test::detail {

/// Called once per allocation request, on the allocating thread, from any thread and at any
/// time (also before main and during exit). Counts it and, if the thread is armed, records a
/// violation. Must not allocate. `kind` unknown means: find it from the stack (sanitizer hooks).
void on_allocation(AllocKind kind, std::size_t size, std::size_t alignment) noexcept;

/// Called once per non-null free, on the freeing thread. Must not allocate.
void on_deallocation() noexcept;

/// Makes the backend live: installs the sanitizer hooks (idempotent; also done before main),
/// nothing for the replacement backend. Defined next to the hooks, so calling it links them.
void install_backend() noexcept;

/// The build's backend.
Backend backend_kind() noexcept;

}  // namespace marvel::test::detail
