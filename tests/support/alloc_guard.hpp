// Test-only allocation guard: counts every heap allocation and records those made while armed.
#pragma once

// How it works. Linking the target `marvel_alloc_guard` replaces the global operator new/delete
// (every form) and the malloc family with counting versions that forward to glibc's allocator;
// under the sanitizer build (MARVEL_SANITIZE) AddressSanitizer keeps its allocator and the guard
// counts through ASan's malloc/free hooks instead. Every allocation, on any thread, bumps the
// process-wide totals(). An allocation made on a thread while that thread is ARMED is also
// recorded as a violation (kind, size, raw stack); the allocation is still performed, so the
// code under test carries on. Arming also forbids Eigen's heap (EIGEN_RUNTIME_NO_MALLOC) and
// records Eigen's "heap allocation is forbidden" assertion as an `eigen` violation.
//
// Threads. Arming is per thread: only allocations made by the arming thread are violations of
// its scopes; other threads' allocations are only counted in totals(). A scope must be armed,
// read and finished on one thread.
//
// No allocation while armed. Arming, recording and finishing allocate nothing (records live in
// fixed buffers, the first kMaxRecordedViolations per scope; later ones are only counted).
// Symbolising (AllocReport::describe, stack_hint) allocates: call it after disarming.
//
// Usage. Tests: include "alloc_guard_catch.hpp" and wrap code in MARVEL_REQUIRE_NO_ALLOCATIONS
// (or arm a NoAllocationScope and end with MARVEL_REQUIRE_NO_ALLOCATIONS_IN(scope)), or call
// measure_allocations(f) and inspect the AllocReport. Bench binaries: arm(Mode::
// abort_on_violation) before the main loop and disarm() after it, or hold a
// NoAllocationScope(Mode::abort_on_violation) around it.
//
// Eigen. Eigen's no-malloc flag is process-wide: while any thread is armed it is off for all;
// the guard's Eigen handler lets unarmed threads' Eigen allocations through unrecorded.

#include <array>
#include <cstddef>
#include <cstdint>
#include <span>
#include <string>
#include <utility>

namespace marvel::test {

/// How an allocation was requested.
enum class AllocKind : std::uint8_t {
  unknown,                             ///< A hooked allocation whose entry point was not found.
  operator_new,                        ///< operator new(size)
  operator_new_array,                  ///< operator new[](size)
  operator_new_nothrow,                ///< operator new(size, nothrow)
  operator_new_array_nothrow,          ///< operator new[](size, nothrow)
  operator_new_aligned,                ///< operator new(size, align_val_t)
  operator_new_array_aligned,          ///< operator new[](size, align_val_t)
  operator_new_aligned_nothrow,        ///< operator new(size, align_val_t, nothrow)
  operator_new_array_aligned_nothrow,  ///< operator new[](size, align_val_t, nothrow)
  malloc,
  calloc,
  realloc,
  reallocarray,
  aligned_alloc,
  posix_memalign,
  memalign,
  valloc,
  pvalloc,
  eigen,  ///< Eigen's runtime no-malloc check fired (its malloc is recorded separately).
};

inline constexpr std::size_t kAllocKindCount = static_cast<std::size_t>(AllocKind::eigen) + 1;

/// Short stable name: "new", "new[]", "new(nothrow)", "new(align)", "malloc", "eigen", ...
[[nodiscard]] const char* to_string(AllocKind kind) noexcept;

/// Whether the kind is one of the eight operator new forms.
[[nodiscard]] constexpr bool is_operator_new(AllocKind kind) noexcept {
  return kind >= AllocKind::operator_new && kind <= AllocKind::operator_new_array_aligned_nothrow;
}

/// How the guard sees allocations in this build.
enum class Backend : std::uint8_t {
  replacement,      ///< The guard's own operator new/delete and malloc family (normal builds).
  sanitizer_hooks,  ///< AddressSanitizer's allocator with malloc/free hooks (MARVEL_SANITIZE).
};

[[nodiscard]] Backend backend() noexcept;

/// What an armed scope does on a violation.
enum class Mode : std::uint8_t {
  record,              ///< Record it (tests read the report after finishing).
  abort_on_violation,  ///< Print kind, size and stack to stderr without allocating, then abort.
};

inline constexpr std::size_t kMaxRecordedViolations = 16;
inline constexpr std::size_t kMaxStackFrames = 32;

/// One allocation made while armed. Plain data; no heap.
struct Violation {
  AllocKind kind = AllocKind::unknown;
  std::size_t size = 0;           ///< Bytes requested (0 for `eigen`: Eigen's check gets no size).
  std::size_t alignment = 0;      ///< Requested alignment; 0 if not an aligned form or not known
                                  ///< (the sanitizer hooks do not report it).
  std::uint32_t frame_count = 0;  ///< Valid entries of `frames`.
  std::uint32_t skip = 0;         ///< Leading frames inside the guard or the allocator.
  std::array<void*, kMaxStackFrames> frames{};  ///< Return addresses, innermost first.
};

/// The symbolised stack of a violation (frames after `skip`), one "at function [module]" per
/// line, at most max_frames lines. Allocates: call only while the calling thread is disarmed.
[[nodiscard]] std::string stack_hint(const Violation& violation, std::size_t max_frames = 8);

namespace detail {
struct ReportWriter;
}  // namespace detail

/// What one arming saw. A value type of fixed size (no heap), copyable.
class AllocReport {
 public:
  /// No allocation was made while armed.
  [[nodiscard]] bool clean() const noexcept { return violation_count_ == 0; }
  /// Allocations made while armed, including those beyond the record buffer.
  [[nodiscard]] std::size_t violation_count() const noexcept { return violation_count_; }
  /// Sum of the sizes of all violations.
  [[nodiscard]] std::size_t violation_bytes() const noexcept { return violation_bytes_; }
  /// Violations of one kind (all of them, not only the recorded ones). Under the sanitizer
  /// backend the kind is read from the stack (the ASan entry point that was called).
  [[nodiscard]] std::size_t count(AllocKind kind) const noexcept {
    return per_kind_[static_cast<std::size_t>(kind)];
  }
  /// Frees made while armed (not violations; reported for information).
  [[nodiscard]] std::size_t deallocation_count() const noexcept { return deallocation_count_; }
  /// The first kMaxRecordedViolations violations, in order.
  [[nodiscard]] std::span<const Violation> recorded() const noexcept {
    return {violations_.data(), recorded_count_};
  }
  /// A human-readable report: count, then each recorded violation's kind, size and symbolised
  /// stack hint. Allocates: call only while the calling thread is disarmed.
  [[nodiscard]] std::string describe(std::size_t max_frames_per_violation = 8) const;

 private:
  friend struct detail::ReportWriter;
  std::size_t violation_count_ = 0;
  std::size_t violation_bytes_ = 0;
  std::size_t deallocation_count_ = 0;
  std::size_t recorded_count_ = 0;
  std::array<std::size_t, kAllocKindCount> per_kind_{};
  std::array<Violation, kMaxRecordedViolations> violations_{};
};

namespace detail {
/// One arming of one thread; the thread's armed recorders form a chain (innermost first) and
/// every violation is recorded in all of them. Owned by a NoAllocationScope or by the thread.
struct Recorder {
  AllocReport report{};
  Mode mode = Mode::record;
  Recorder* previous = nullptr;
  bool linked = false;
};
}  // namespace detail

/// RAII arming of the calling thread. Scopes nest: an inner scope starts its own counts at zero
/// and its violations are also violations of the enclosing scopes. Construct, finish and
/// destroy on the same thread, innermost first. Not copyable or movable (it is linked into the
/// thread's chain by address). About 5 KiB: fine on a test stack.
class NoAllocationScope {
 public:
  explicit NoAllocationScope(Mode mode = Mode::record) noexcept;
  ~NoAllocationScope();
  NoAllocationScope(const NoAllocationScope&) = delete;
  NoAllocationScope& operator=(const NoAllocationScope&) = delete;
  NoAllocationScope(NoAllocationScope&&) = delete;
  NoAllocationScope& operator=(NoAllocationScope&&) = delete;

  /// Disarms (idempotent) and returns the final report, valid for the scope's lifetime.
  const AllocReport& finish() noexcept;
  /// The report so far (final after finish()).
  [[nodiscard]] const AllocReport& report() const noexcept { return recorder_.report; }
  [[nodiscard]] bool armed() const noexcept { return recorder_.linked; }

 private:
  detail::Recorder recorder_;
};

/// Arms the calling thread's own recorder (for code that cannot hold a scope, e.g. a bench main
/// loop). Re-arming while armed resets its counts. Independent of NoAllocationScope instances.
void arm(Mode mode = Mode::record) noexcept;

/// Disarms what arm() armed on this thread and returns its report (clean if not armed).
AllocReport disarm() noexcept;

/// Whether the calling thread has any armed scope (arm() or NoAllocationScope).
[[nodiscard]] bool is_armed() noexcept;

/// Runs f() with the calling thread armed and returns what it allocated.
template <class F>
[[nodiscard]] AllocReport measure_allocations(F&& f, Mode mode = Mode::record) {
  NoAllocationScope scope(mode);
  std::forward<F>(f)();
  return scope.finish();
}

/// Process-wide counts since start, every thread, armed or not. Relaxed atomic reads.
struct AllocTotals {
  std::uint64_t allocations = 0;    ///< Allocation calls (new, malloc, calloc, realloc, ...).
  std::uint64_t deallocations = 0;  ///< Non-null frees (delete, free; realloc of a non-null
                                    ///< pointer counts as one allocation and one free).
  std::uint64_t bytes = 0;          ///< Bytes requested by those allocation calls.
};

[[nodiscard]] AllocTotals totals() noexcept;

/// Whether the counting backend really sees allocations (malloc and operator new both bump
/// totals). Arming aborts with a message if it does not, so a missing link cannot pass silently.
[[nodiscard]] bool backend_is_live() noexcept;

/// Keeps the optimiser from eliding an allocation whose result is otherwise unused (C++14 lets
/// it drop new/delete and malloc/free pairs). Use it on pointers made in guarded test code.
inline void keep_alive(const volatile void* pointer) noexcept {
  asm volatile("" : : "g"(pointer) : "memory");
}

}  // namespace marvel::test
