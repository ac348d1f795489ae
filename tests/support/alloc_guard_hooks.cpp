// The allocation guard's hooks: replacement operator new/delete and malloc family, or ASan hooks.
//
// Replacement backend (normal builds): every form of the global operator new/delete and the
// malloc family are defined here, report to the recorder (alloc_guard.cpp) and forward to
// glibc's allocator through its exported __libc_* entry points, so memory from any path (libc,
// libstdc++, ours) stays interchangeable. Sanitizer backend (MARVEL_SANITIZE): AddressSanitizer
// owns malloc and new; nothing is replaced and ASan's malloc/free hooks do the reporting.
//
// Linking: this object is forced into every executable that links marvel_alloc_guard by the
// -Wl,--undefined=marvel_alloc_guard_link_anchor interface link option (see CMakeLists.txt).
#include <cerrno>
#include <cstddef>
#include <cstdint>
#include <cstdlib>
#include <new>

#include <malloc.h>

#include "alloc_guard.hpp"
#include "alloc_guard_internal.hpp"

/// Referenced by the interface link option, so that the static library member holding the
/// hooks is always pulled in.
extern "C" {
extern const int marvel_alloc_guard_link_anchor;
const int marvel_alloc_guard_link_anchor = 1;
}

#if defined(MARVEL_SANITIZE) || defined(__SANITIZE_ADDRESS__)

#if __has_include(<sanitizer/allocator_interface.h>)
#include <sanitizer/allocator_interface.h>
#else
// GCC does not install the sanitizer headers; libasan exports this (compiler-rt interface).
extern "C" int __sanitizer_install_malloc_and_free_hooks(void (*malloc_hook)(const volatile void*,
                                                                             std::size_t),
                                                         void (*free_hook)(const volatile void*));
#endif

#include <atomic>

namespace {

// Called by ASan after every user allocation (malloc family and operator new alike), on the
// allocating thread. The kind is found from the stack by the recorder.
void malloc_hook(const volatile void* /*pointer*/, std::size_t size) {
  marvel::test::detail::on_allocation(marvel::test::AllocKind::unknown, size, 0);
  asm volatile("" ::: "memory");  // keep this frame (no tail call)
}

// Called by ASan before every user free.
void free_hook(const volatile void* pointer) {
  if (pointer != nullptr) marvel::test::detail::on_deallocation();
}

std::atomic<bool> g_installed{false};

// Installs the hooks before main, while the process has one thread (ASan's requirement).
[[gnu::constructor]] void install_at_startup() { marvel::test::detail::install_backend(); }

}  // namespace

namespace marvel::test::detail {

void install_backend() noexcept {
  if (g_installed.exchange(true)) return;
  __sanitizer_install_malloc_and_free_hooks(&malloc_hook, &free_hook);
}

Backend backend_kind() noexcept { return Backend::sanitizer_hooks; }

}  // namespace marvel::test::detail

#else  // replacement backend

// glibc's allocator under its exported internal names (stable GLIBC_2.2.5 symbols).
extern "C" {
void* __libc_malloc(std::size_t size) noexcept;
void* __libc_calloc(std::size_t count, std::size_t size) noexcept;
void* __libc_realloc(void* pointer, std::size_t size) noexcept;
void __libc_free(void* pointer) noexcept;
void* __libc_memalign(std::size_t alignment, std::size_t size) noexcept;
void* __libc_valloc(std::size_t size) noexcept;
void* __libc_pvalloc(std::size_t size) noexcept;
}

namespace marvel::test::detail {

void install_backend() noexcept {}

Backend backend_kind() noexcept { return Backend::replacement; }

}  // namespace marvel::test::detail

namespace {

using marvel::test::AllocKind;
using marvel::test::detail::on_allocation;
using marvel::test::detail::on_deallocation;

// Obtains memory for operator new: retries through the new_handler, throws bad_alloc.
void* new_memory(std::size_t size, std::size_t alignment) {
  if (size == 0) size = 1;
  for (;;) {
    void* p = alignment == 0 ? __libc_malloc(size) : __libc_memalign(alignment, size);
    if (p != nullptr) return p;
    const std::new_handler handler = std::get_new_handler();
    if (handler == nullptr) throw std::bad_alloc();
    handler();
  }
}

void* new_memory_nothrow(std::size_t size, std::size_t alignment) noexcept {
  try {
    return new_memory(size, alignment);
  } catch (...) {
    return nullptr;
  }
}

std::size_t to_size(std::align_val_t alignment) noexcept {
  return static_cast<std::size_t>(alignment);
}

void release(void* pointer) noexcept {
  if (pointer == nullptr) return;
  on_deallocation();
  __libc_free(pointer);
}

bool is_power_of_two(std::size_t value) noexcept {
  return value != 0 && (value & (value - 1)) == 0;
}

}  // namespace

// ---- operator new, every replaceable form ----

void* operator new(std::size_t size) {
  on_allocation(AllocKind::operator_new, size, 0);
  return new_memory(size, 0);
}

void* operator new[](std::size_t size) {
  on_allocation(AllocKind::operator_new_array, size, 0);
  return new_memory(size, 0);
}

void* operator new(std::size_t size, const std::nothrow_t&) noexcept {
  on_allocation(AllocKind::operator_new_nothrow, size, 0);
  return new_memory_nothrow(size, 0);
}

void* operator new[](std::size_t size, const std::nothrow_t&) noexcept {
  on_allocation(AllocKind::operator_new_array_nothrow, size, 0);
  return new_memory_nothrow(size, 0);
}

void* operator new(std::size_t size, std::align_val_t alignment) {
  on_allocation(AllocKind::operator_new_aligned, size, to_size(alignment));
  return new_memory(size, to_size(alignment));
}

void* operator new[](std::size_t size, std::align_val_t alignment) {
  on_allocation(AllocKind::operator_new_array_aligned, size, to_size(alignment));
  return new_memory(size, to_size(alignment));
}

void* operator new(std::size_t size, std::align_val_t alignment, const std::nothrow_t&) noexcept {
  on_allocation(AllocKind::operator_new_aligned_nothrow, size, to_size(alignment));
  return new_memory_nothrow(size, to_size(alignment));
}

void* operator new[](std::size_t size, std::align_val_t alignment, const std::nothrow_t&) noexcept {
  on_allocation(AllocKind::operator_new_array_aligned_nothrow, size, to_size(alignment));
  return new_memory_nothrow(size, to_size(alignment));
}

// ---- operator delete, every replaceable form ----

void operator delete(void* pointer) noexcept { release(pointer); }
void operator delete[](void* pointer) noexcept { release(pointer); }
void operator delete(void* pointer, const std::nothrow_t&) noexcept { release(pointer); }
void operator delete[](void* pointer, const std::nothrow_t&) noexcept { release(pointer); }
void operator delete(void* pointer, std::size_t) noexcept { release(pointer); }
void operator delete[](void* pointer, std::size_t) noexcept { release(pointer); }
void operator delete(void* pointer, std::align_val_t) noexcept { release(pointer); }
void operator delete[](void* pointer, std::align_val_t) noexcept { release(pointer); }
void operator delete(void* pointer, std::size_t, std::align_val_t) noexcept { release(pointer); }
void operator delete[](void* pointer, std::size_t, std::align_val_t) noexcept { release(pointer); }
void operator delete(void* pointer, std::align_val_t, const std::nothrow_t&) noexcept {
  release(pointer);
}
void operator delete[](void* pointer, std::align_val_t, const std::nothrow_t&) noexcept {
  release(pointer);
}

// ---- the malloc family ----

extern "C" {

void* malloc(std::size_t size) noexcept {
  on_allocation(AllocKind::malloc, size, 0);
  return __libc_malloc(size);
}

void free(void* pointer) noexcept { release(pointer); }

void* calloc(std::size_t count, std::size_t size) noexcept {
  std::size_t bytes = 0;
  if (__builtin_mul_overflow(count, size, &bytes)) bytes = SIZE_MAX;
  on_allocation(AllocKind::calloc, bytes, 0);
  return __libc_calloc(count, size);
}

void* realloc(void* pointer, std::size_t size) noexcept {
  if (pointer != nullptr && size == 0) {  // glibc frees and returns null
    on_deallocation();
    return __libc_realloc(pointer, size);
  }
  on_allocation(AllocKind::realloc, size, 0);
  if (pointer != nullptr) on_deallocation();
  return __libc_realloc(pointer, size);
}

void* reallocarray(void* pointer, std::size_t count, std::size_t size) noexcept {
  std::size_t bytes = 0;
  if (__builtin_mul_overflow(count, size, &bytes)) {
    on_allocation(AllocKind::reallocarray, SIZE_MAX, 0);
    errno = ENOMEM;
    return nullptr;
  }
  if (pointer != nullptr && bytes == 0) {
    on_deallocation();
    return __libc_realloc(pointer, 0);
  }
  on_allocation(AllocKind::reallocarray, bytes, 0);
  if (pointer != nullptr) on_deallocation();
  return __libc_realloc(pointer, bytes);
}

void* aligned_alloc(std::size_t alignment, std::size_t size) noexcept {
  on_allocation(AllocKind::aligned_alloc, size, alignment);
  return __libc_memalign(alignment, size);
}

int posix_memalign(void** out, std::size_t alignment, std::size_t size) noexcept {
  on_allocation(AllocKind::posix_memalign, size, alignment);
  if (!is_power_of_two(alignment) || alignment % sizeof(void*) != 0) return EINVAL;
  const int saved_errno = errno;
  void* p = __libc_memalign(alignment, size);
  errno = saved_errno;
  if (p == nullptr) return ENOMEM;
  *out = p;
  return 0;
}

void* memalign(std::size_t alignment, std::size_t size) noexcept {
  on_allocation(AllocKind::memalign, size, alignment);
  return __libc_memalign(alignment, size);
}

void* valloc(std::size_t size) noexcept {
  on_allocation(AllocKind::valloc, size, 0);
  return __libc_valloc(size);
}

void* pvalloc(std::size_t size) noexcept {
  on_allocation(AllocKind::pvalloc, size, 0);
  return __libc_pvalloc(size);
}

}  // extern "C"

#endif  // backend
