// Catch2 v2 assertions for the allocation guard: fail a test whose guarded code allocates.
#pragma once

#include <catch2/catch.hpp>

#include "alloc_guard.hpp"

// MARVEL_REQUIRE_NO_ALLOCATIONS(code...) arms the calling thread, runs the code (a statement,
// several statements, or a { block }; commas are fine), disarms and, if anything allocated,
// fails the test with the count and each violation's kind, size and symbolised stack.
// MARVEL_CHECK_NO_ALLOCATIONS does the same but lets the test continue. Locals declared in the
// code are destroyed while still armed (their frees are counted, but are not violations).
// Do not put Catch2 assertions inside the guarded code: Catch allocates.
#define MARVEL_REQUIRE_NO_ALLOCATIONS(...) \
  MARVEL_ALLOC_GUARD_RUN_(FAIL, MARVEL_ALLOC_GUARD_NAME_(scope, __LINE__), __VA_ARGS__)
#define MARVEL_CHECK_NO_ALLOCATIONS(...) \
  MARVEL_ALLOC_GUARD_RUN_(FAIL_CHECK, MARVEL_ALLOC_GUARD_NAME_(scope, __LINE__), __VA_ARGS__)

// MARVEL_REQUIRE_NO_ALLOCATIONS_IN(scope) finishes a marvel::test::NoAllocationScope the test
// armed itself and fails the test the same way if it saw an allocation.
#define MARVEL_REQUIRE_NO_ALLOCATIONS_IN(scope) \
  MARVEL_ALLOC_GUARD_CHECK_REPORT_(FAIL, (scope).finish())
#define MARVEL_CHECK_NO_ALLOCATIONS_IN(scope) \
  MARVEL_ALLOC_GUARD_CHECK_REPORT_(FAIL_CHECK, (scope).finish())

// ---- implementation ----

#define MARVEL_ALLOC_GUARD_CAT2_(a, b) a##b
#define MARVEL_ALLOC_GUARD_CAT_(a, b) MARVEL_ALLOC_GUARD_CAT2_(a, b)
#define MARVEL_ALLOC_GUARD_NAME_(name, line) \
  MARVEL_ALLOC_GUARD_CAT_(marvel_alloc_guard_##name##_, line)

#define MARVEL_ALLOC_GUARD_CHECK_REPORT_(fail_macro, report_expression)                  \
  do {                                                                                   \
    const ::marvel::test::AllocReport& marvel_alloc_guard_report_ = (report_expression); \
    if (marvel_alloc_guard_report_.clean()) {                                            \
      SUCCEED("no heap allocation while armed");                                         \
    } else {                                                                             \
      fail_macro(marvel_alloc_guard_report_.describe());                                 \
    }                                                                                    \
  } while (false)

#define MARVEL_ALLOC_GUARD_RUN_(fail_macro, scope_name, ...)           \
  do {                                                                 \
    ::marvel::test::NoAllocationScope scope_name;                      \
    { __VA_ARGS__; }                                                   \
    MARVEL_ALLOC_GUARD_CHECK_REPORT_(fail_macro, scope_name.finish()); \
  } while (false)
