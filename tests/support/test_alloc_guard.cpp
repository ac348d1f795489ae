// Self-tests of the allocation guard: every allocation form is caught while armed; clean passes.
#include <catch2/catch.hpp>

#include <malloc.h>
#include <sys/wait.h>
#include <unistd.h>

#include <array>
#include <atomic>
#include <csignal>
#include <cstddef>
#include <cstdint>
#include <cstdlib>
#include <functional>
#include <memory>
#include <new>
#include <span>
#include <string>
#include <thread>
#include <vector>

#include "alloc_guard.hpp"
#include "alloc_guard_catch.hpp"
#include "marvel/core/eigen.hpp"

namespace Catch {
template <>
struct StringMaker<marvel::test::AllocKind> {
  static std::string convert(marvel::test::AllocKind kind) { return marvel::test::to_string(kind); }
};
}  // namespace Catch

namespace marvel::test::selftest {

// External linkage and never inlined, so a report's stack hint can name it (dynamic symbol).
[[gnu::noinline]] char* marvel_alloc_guard_selftest_allocate(std::size_t size);
char* marvel_alloc_guard_selftest_allocate(std::size_t size) {
  char* block = new char[size];
  keep_alive(block);
  block[0] = 1;  // not a tail call: this frame stays on the stack
  return block;
}

}  // namespace marvel::test::selftest

namespace {

using marvel::test::AllocKind;
using marvel::test::AllocReport;
using marvel::test::AllocTotals;
using marvel::test::Backend;
using marvel::test::keep_alive;
using marvel::test::measure_allocations;
using marvel::test::Mode;
using marvel::test::NoAllocationScope;
using marvel::test::Violation;
using marvel::test::selftest::marvel_alloc_guard_selftest_allocate;

struct alignas(64) Aligned64 {
  std::array<std::byte, 64> bytes;
};

constexpr bool kSanitizerBuild =
#if defined(MARVEL_SANITIZE)
    true;
#else
    false;
#endif

bool contains(const std::string& text, const std::string& part) {
  return text.find(part) != std::string::npos;
}

// The report holds exactly one violation, of `kind` and `size` bytes, with a stack.
void check_single(const AllocReport& report, AllocKind kind, std::size_t size) {
  INFO(report.describe());
  REQUIRE(report.violation_count() == 1);
  REQUIRE(report.recorded().size() == 1);
  const Violation& v = report.recorded()[0];
  CHECK(v.kind == kind);
  CHECK(report.count(kind) == 1);
  CHECK(v.size == size);
  CHECK(report.violation_bytes() == size);
  CHECK(v.frame_count > v.skip);
}

// Runs `child` in a forked process with stderr captured; returns its wait status and output.
struct ChildOutcome {
  int status = 0;
  std::string error_output;
};

template <class F>
ChildOutcome run_in_child(F child) {
  int fds[2];
  REQUIRE(::pipe(fds) == 0);
  const pid_t pid = ::fork();
  REQUIRE(pid >= 0);
  if (pid == 0) {
    // The child must die by the signal itself: drop Catch2's fatal-signal handler (it would
    // report to the parent's stdout), and keep the child's stdout out of the test output.
    std::signal(SIGABRT, SIG_DFL);
    ::dup2(fds[1], STDERR_FILENO);
    ::dup2(fds[1], STDOUT_FILENO);
    ::close(fds[0]);
    ::close(fds[1]);
    child();
    ::_exit(0);
  }
  ::close(fds[1]);
  ChildOutcome outcome;
  char buffer[512];
  for (;;) {
    const ssize_t n = ::read(fds[0], buffer, sizeof buffer);
    if (n <= 0) break;
    outcome.error_output.append(buffer, static_cast<std::size_t>(n));
  }
  ::close(fds[0]);
  REQUIRE(::waitpid(pid, &outcome.status, 0) == pid);
  return outcome;
}

// Whether a symbolised stack names a Catch2 test case function (a static function, named
// through the executable's symbol table: C_A_T_C_H_T_E_S_T_<n> in Catch2 2.13, older versions
// ____C_A_T_C_H____T_E_S_T____<n>).
bool names_a_test_case(const std::string& text) {
  return contains(text, "C_A_T_C_H_T_E_S_T_") || contains(text, "____C_A_T_C_H____T_E_S_T____");
}

bool aborted(int status) { return WIFSIGNALED(status) && WTERMSIG(status) == SIGABRT; }

volatile double g_sink = 0.0;

}  // namespace

// ---- the backend ----

TEST_CASE("alloc guard: linking the target installs a live counting backend", "[alloc_guard]") {
  REQUIRE(marvel::test::backend_is_live());
  CHECK(marvel::test::backend() ==
        (kSanitizerBuild ? Backend::sanitizer_hooks : Backend::replacement));

  const AllocTotals before = marvel::test::totals();
  void* block = std::malloc(24);
  keep_alive(block);
  const AllocTotals after_malloc = marvel::test::totals();
  std::free(block);
  const AllocTotals after_free = marvel::test::totals();
  int* object = new int(5);
  keep_alive(object);
  const AllocTotals after_new = marvel::test::totals();
  delete object;
  const AllocTotals after_delete = marvel::test::totals();

  CHECK(after_malloc.allocations - before.allocations == 1);
  CHECK(after_malloc.bytes - before.bytes == 24);
  CHECK(after_free.deallocations - after_malloc.deallocations == 1);
  CHECK(after_new.allocations - after_free.allocations == 1);
  CHECK(after_new.bytes - after_free.bytes == sizeof(int));
  CHECK(after_delete.deallocations - after_new.deallocations == 1);
  CHECK_FALSE(marvel::test::is_armed());
}

// ---- every form is caught, with kind and size ----

TEST_CASE("alloc guard: operator new is a violation", "[alloc_guard]") {
  int* p = nullptr;
  const AllocReport report = measure_allocations([&] {
    p = new int(7);
    keep_alive(p);
  });
  CHECK(*p == 7);  // the allocation was still performed
  delete p;
  check_single(report, AllocKind::operator_new, sizeof(int));
}

TEST_CASE("alloc guard: operator new[] records the array size", "[alloc_guard]") {
  char* p = nullptr;
  const AllocReport report = measure_allocations([&] {
    p = new char[1000];
    keep_alive(p);
  });
  p[999] = 'x';
  delete[] p;
  check_single(report, AllocKind::operator_new_array, 1000);
}

TEST_CASE("alloc guard: nothrow new, single and array", "[alloc_guard]") {
  double* single = nullptr;
  int* array = nullptr;
  const AllocReport first = measure_allocations([&] {
    single = new (std::nothrow) double(1.5);
    keep_alive(single);
  });
  const AllocReport second = measure_allocations([&] {
    array = new (std::nothrow) int[10];
    keep_alive(array);
  });
  REQUIRE(single != nullptr);
  REQUIRE(array != nullptr);
  delete single;
  delete[] array;
  check_single(first, AllocKind::operator_new_nothrow, sizeof(double));
  check_single(second, AllocKind::operator_new_array_nothrow, 10 * sizeof(int));
}

TEST_CASE("alloc guard: aligned new of an alignas(64) type, every form", "[alloc_guard]") {
  Aligned64* single = nullptr;
  Aligned64* array = nullptr;
  Aligned64* nothrow_single = nullptr;
  Aligned64* nothrow_array = nullptr;
  const AllocReport r1 = measure_allocations([&] {
    single = new Aligned64;
    keep_alive(single);
  });
  const AllocReport r2 = measure_allocations([&] {
    array = new Aligned64[3];
    keep_alive(array);
  });
  const AllocReport r3 = measure_allocations([&] {
    nothrow_single = new (std::nothrow) Aligned64;
    keep_alive(nothrow_single);
  });
  const AllocReport r4 = measure_allocations([&] {
    nothrow_array = new (std::nothrow) Aligned64[2];
    keep_alive(nothrow_array);
  });
  CHECK(reinterpret_cast<std::uintptr_t>(single) % 64 == 0);
  CHECK(reinterpret_cast<std::uintptr_t>(array) % 64 == 0);
  delete single;
  delete[] array;
  delete nothrow_single;
  delete[] nothrow_array;
  check_single(r1, AllocKind::operator_new_aligned, sizeof(Aligned64));
  check_single(r2, AllocKind::operator_new_array_aligned, 3 * sizeof(Aligned64));
  check_single(r3, AllocKind::operator_new_aligned_nothrow, sizeof(Aligned64));
  check_single(r4, AllocKind::operator_new_array_aligned_nothrow, 2 * sizeof(Aligned64));
  if (marvel::test::backend() == Backend::replacement) {
    // The ASan hooks report no alignment; the replacement sees it.
    CHECK(r1.recorded()[0].alignment == 64);
    CHECK(r2.recorded()[0].alignment == 64);
  }
}

TEST_CASE("alloc guard: malloc, calloc, realloc, reallocarray", "[alloc_guard]") {
  void* m = nullptr;
  void* c = nullptr;
  void* r = std::malloc(16);  // disarmed: not a violation
  void* ra = nullptr;
  const AllocReport rm = measure_allocations([&] {
    m = std::malloc(123);
    keep_alive(m);
  });
  const AllocReport rc = measure_allocations([&] {
    c = std::calloc(10, 8);
    keep_alive(c);
  });
  const AllocReport rr = measure_allocations([&] {
    r = std::realloc(r, 4096);
    keep_alive(r);
  });
  const AllocReport rra = measure_allocations([&] {
    ra = ::reallocarray(nullptr, 10, 10);
    keep_alive(ra);
  });
  REQUIRE(m != nullptr);
  REQUIRE(c != nullptr);
  REQUIRE(r != nullptr);
  REQUIRE(ra != nullptr);
  CHECK(static_cast<unsigned char*>(c)[79] == 0);
  std::free(m);
  std::free(c);
  std::free(r);
  std::free(ra);
  check_single(rm, AllocKind::malloc, 123);
  check_single(rc, AllocKind::calloc, 80);
  check_single(rr, AllocKind::realloc, 4096);
  CHECK(rr.deallocation_count() == 1);  // the old block
  check_single(rra, AllocKind::reallocarray, 100);
}

TEST_CASE("alloc guard: aligned_alloc, posix_memalign, memalign, valloc, pvalloc",
          "[alloc_guard]") {
  void* a = nullptr;
  void* pm = nullptr;
  void* ma = nullptr;
  void* va = nullptr;
  void* pv = nullptr;
  int rc = -1;
  const AllocReport ra = measure_allocations([&] {
    a = std::aligned_alloc(64, 128);
    keep_alive(a);
  });
  const AllocReport rpm = measure_allocations([&] {
    rc = ::posix_memalign(&pm, 64, 200);
    keep_alive(pm);
  });
  const AllocReport rma = measure_allocations([&] {
    ma = ::memalign(32, 100);
    keep_alive(ma);
  });
  const AllocReport rva = measure_allocations([&] {
    va = ::valloc(100);
    keep_alive(va);
  });
  const AllocReport rpv = measure_allocations([&] {
    pv = ::pvalloc(100);
    keep_alive(pv);
  });
  REQUIRE(rc == 0);
  CHECK(reinterpret_cast<std::uintptr_t>(a) % 64 == 0);
  CHECK(reinterpret_cast<std::uintptr_t>(pm) % 64 == 0);
  CHECK(reinterpret_cast<std::uintptr_t>(ma) % 32 == 0);
  std::free(a);
  std::free(pm);
  std::free(ma);
  std::free(va);
  std::free(pv);
  check_single(ra, AllocKind::aligned_alloc, 128);
  check_single(rpm, AllocKind::posix_memalign, 200);
  check_single(rma, AllocKind::memalign, 100);
  check_single(rva, AllocKind::valloc, 100);
  // ASan rounds a pvalloc request up to the page before its hook sees it.
  REQUIRE(rpv.violation_count() == 1);
  CHECK(rpv.recorded()[0].kind == AllocKind::pvalloc);
  CHECK(rpv.recorded()[0].size >= 100);
  if (marvel::test::backend() == Backend::replacement) {
    CHECK(ra.recorded()[0].alignment == 64);
    CHECK(rpm.recorded()[0].alignment == 64);
  }
}

TEST_CASE("alloc guard: library containers allocate through new", "[alloc_guard]") {
  std::vector<int> vector;
  std::string text;
  std::function<int()> function;

  const AllocReport rv = measure_allocations([&] {
    vector.push_back(42);
    keep_alive(vector.data());
  });
  const AllocReport rs = measure_allocations([&] {
    text.assign(100, 'x');  // far beyond the small-string buffer
    keep_alive(text.data());
  });
  const AllocReport rf = measure_allocations([&] {
    std::array<int, 32> big{};
    big[3] = 7;
    function = [big] { return big[3]; };  // too big for std::function's local buffer
    keep_alive(&function);
  });
  CHECK(function() == 7);

  INFO(rv.describe());
  INFO(rs.describe());
  INFO(rf.describe());
  REQUIRE(rv.violation_count() >= 1);
  CHECK(rv.count(AllocKind::operator_new) == rv.violation_count());
  CHECK(rv.recorded()[0].size >= sizeof(int));
  REQUIRE(rs.violation_count() >= 1);
  CHECK(rs.count(AllocKind::operator_new) == rs.violation_count());
  CHECK(rs.recorded()[0].size >= 101);
  REQUIRE(rf.violation_count() >= 1);
  CHECK(rf.count(AllocKind::operator_new) == rf.violation_count());
  bool saw_capture = false;
  for (const Violation& v : rf.recorded()) saw_capture = saw_capture || v.size >= 32 * sizeof(int);
  CHECK(saw_capture);
}

TEST_CASE("alloc guard: a dynamic Eigen matrix is an eigen and a malloc violation",
          "[alloc_guard]") {
  double corner = 0.0;
  const AllocReport report = measure_allocations([&] {
    Eigen::MatrixXd m(50, 50);  // Eigen's runtime no-malloc check fires, then Eigen allocates
    keep_alive(m.data());
    m.setConstant(2.0);
    corner = m(49, 49);
  });
  CHECK(corner == 2.0);  // Eigen went on after the recorded assertion
  const std::string text = report.describe();
  INFO(text);
  CHECK(report.count(AllocKind::eigen) >= 1);
  CHECK(report.count(AllocKind::malloc) >= 1);
  bool saw_block = false;
  for (const Violation& v : report.recorded()) {
    saw_block = saw_block || (v.kind == AllocKind::malloc && v.size >= 50 * 50 * sizeof(double));
  }
  CHECK(saw_block);
  CHECK(contains(text, "eigen"));
  for (const Violation& v : report.recorded()) {
    const std::string hint = marvel::test::stack_hint(v, 16);
    INFO(hint);
    CHECK(names_a_test_case(hint));
    CHECK_FALSE(contains(hint, "alloc_guard.cpp"));
    CHECK_FALSE(contains(hint, "eigen_assert_handler"));
    CHECK_FALSE(contains(hint, "on_allocation"));
  }
  CHECK(Eigen::internal::is_malloc_allowed());  // disarming restored Eigen's flag
}

// ---- clean code ----

TEST_CASE("alloc guard: fixed-size Eigen, std::array, arithmetic and spans pass", "[alloc_guard]") {
  Eigen::Matrix4d a;
  a << 4, 1, 0, 0, 1, 5, 1, 0, 0, 1, 6, 1, 0, 0, 1, 7;

  // The macro, on clean code (its failing side is tested through the report below).
  MARVEL_REQUIRE_NO_ALLOCATIONS({
    const Eigen::Matrix4d b = a * a.transpose() + Eigen::Matrix4d::Identity();
    const Eigen::Matrix4d inverse = b.inverse();
    const Eigen::Vector3d axis = Eigen::Vector3d::UnitX().cross(Eigen::Vector3d::UnitY());
    std::array<double, 16> values{};
    for (std::size_t i = 0; i < values.size(); ++i) {
      values[i] = inverse(static_cast<Eigen::Index>(i % 4), static_cast<Eigen::Index>(i / 4));
    }
    double sum = axis.z();
    for (const double x : std::span<const double>(values)) sum += x * 2.0 + 1.0;
    g_sink = sum;
  });

  const AllocReport report = measure_allocations([&] {
    Eigen::Matrix4d power = Eigen::Matrix4d::Identity();
    for (int i = 0; i < 8; ++i) power = power * a;
    g_sink = power.trace();
  });
  CHECK(report.clean());
  CHECK(report.violation_count() == 0);
  CHECK(report.recorded().empty());
  CHECK(report.describe() == "no heap allocation while armed");

  NoAllocationScope scope;
  g_sink = a.determinant();
  MARVEL_REQUIRE_NO_ALLOCATIONS_IN(scope);
}

TEST_CASE("alloc guard: arming, recording and disarming allocate nothing", "[alloc_guard]") {
  { NoAllocationScope warm_up; }  // the first arming's one-time set-up
  const AllocTotals before = marvel::test::totals();
  {
    NoAllocationScope scope;
    NoAllocationScope inner(Mode::record);
    (void)inner.finish();
    (void)scope.finish();
  }
  marvel::test::arm();
  const AllocReport report = marvel::test::disarm();
  const AllocTotals after = marvel::test::totals();
  CHECK(after.allocations == before.allocations);
  CHECK(report.clean());
}

TEST_CASE("alloc guard: the record buffer keeps the first 16, counts them all", "[alloc_guard]") {
  constexpr std::size_t kBlocks = 20;
  std::array<void*, kBlocks> blocks{};
  const AllocReport report = measure_allocations([&] {
    for (std::size_t i = 0; i < kBlocks; ++i) {
      blocks[i] = std::malloc(10 + i);
      keep_alive(blocks[i]);
    }
  });
  for (void* block : blocks) std::free(block);
  std::size_t expected_bytes = 0;
  for (std::size_t i = 0; i < kBlocks; ++i) expected_bytes += 10 + i;
  CHECK(report.violation_count() == kBlocks);
  CHECK(report.count(AllocKind::malloc) == kBlocks);
  REQUIRE(report.recorded().size() == marvel::test::kMaxRecordedViolations);
  CHECK(report.violation_bytes() == expected_bytes);
  for (std::size_t i = 0; i < report.recorded().size(); ++i) {
    CHECK(report.recorded()[i].size == 10 + i);
  }
  CHECK(contains(report.describe(), "first 16 recorded"));
}

// ---- the report ----

TEST_CASE("alloc guard: the report names kind, size and the allocating function", "[alloc_guard]") {
  NoAllocationScope scope;
  char* block = marvel_alloc_guard_selftest_allocate(1000);
  const AllocReport& report = scope.finish();
  delete[] block;

  const std::string text = report.describe();
  INFO(text);
  REQUIRE(report.violation_count() == 1);
  CHECK(contains(text, "1 heap allocation"));
  CHECK(contains(text, "new[] of 1000 bytes"));
  CHECK(contains(text, "marvel_alloc_guard_selftest_allocate"));
  CHECK(names_a_test_case(text));
  // The guard's and the allocator's frames are skipped: the first frame is the caller of new[].
  const std::string first = marvel::test::stack_hint(report.recorded()[0], 1);
  INFO(first);
  CHECK(contains(first, "marvel_alloc_guard_selftest_allocate"));
}

// ---- arming semantics ----

TEST_CASE("alloc guard: disarmed allocations are counted in totals, not as violations",
          "[alloc_guard]") {
  NoAllocationScope scope;
  const AllocReport& report = scope.finish();
  CHECK_FALSE(scope.armed());
  CHECK_FALSE(marvel::test::is_armed());

  const AllocTotals before = marvel::test::totals();
  void* block = std::malloc(64);
  keep_alive(block);
  char* array = new char[32];
  keep_alive(array);
  const AllocTotals after = marvel::test::totals();
  std::free(block);
  delete[] array;

  CHECK(report.clean());
  CHECK(after.allocations - before.allocations == 2);
  CHECK(after.bytes - before.bytes == 96);
}

TEST_CASE("alloc guard: nested scopes and re-arming reset the per-arming counts", "[alloc_guard]") {
  std::array<void*, 4> blocks{};
  AllocReport inner_report;
  NoAllocationScope outer;
  blocks[0] = std::malloc(1);
  keep_alive(blocks[0]);
  {
    NoAllocationScope inner;
    blocks[1] = std::malloc(2);
    keep_alive(blocks[1]);
    blocks[2] = std::malloc(3);
    keep_alive(blocks[2]);
    inner_report = inner.finish();
  }
  const bool still_armed = marvel::test::is_armed();
  blocks[3] = std::malloc(4);
  keep_alive(blocks[3]);
  const AllocReport& outer_report = outer.finish();
  for (void* block : blocks) std::free(block);

  CHECK(still_armed);
  CHECK(inner_report.violation_count() == 2);
  CHECK(inner_report.violation_bytes() == 5);
  CHECK(outer_report.violation_count() == 4);  // the inner scope's violations are also its own
  CHECK(outer_report.violation_bytes() == 10);
  CHECK_FALSE(marvel::test::is_armed());

  // arm()/disarm(): re-arming starts over.
  marvel::test::arm();
  void* first = std::malloc(7);
  keep_alive(first);
  marvel::test::arm();
  void* second = std::malloc(9);
  keep_alive(second);
  const AllocReport rearmed = marvel::test::disarm();
  const AllocReport again = marvel::test::disarm();  // not armed: clean
  std::free(first);
  std::free(second);
  REQUIRE(rearmed.violation_count() == 1);
  CHECK(rearmed.recorded()[0].size == 9);
  CHECK(again.clean());
  CHECK_FALSE(marvel::test::is_armed());
}

TEST_CASE("alloc guard: another thread's allocations are not this thread's violations",
          "[alloc_guard]") {
  std::atomic<int> phase{0};
  bool worker_armed = true;
  std::thread worker([&] {
    while (phase.load() != 1) std::this_thread::yield();
    std::vector<int> numbers(1000, 1);
    keep_alive(numbers.data());
    // Eigen's no-malloc flag is process-wide: the guard lets unarmed threads allocate.
    Eigen::MatrixXd m = Eigen::MatrixXd::Constant(20, 20, 1.0);
    keep_alive(m.data());
    worker_armed = marvel::test::is_armed();
    phase.store(2);
  });
  const AllocTotals before = marvel::test::totals();
  NoAllocationScope scope;
  phase.store(1);
  while (phase.load() != 2) std::this_thread::yield();
  const AllocReport report = scope.finish();
  const AllocTotals after = marvel::test::totals();
  worker.join();

  INFO(report.describe());
  CHECK(report.clean());
  CHECK_FALSE(worker_armed);
  CHECK(after.allocations - before.allocations >= 2);  // seen in totals
}

TEST_CASE("alloc guard: two armed threads each record only their own", "[alloc_guard]") {
  std::atomic<int> phase{0};
  AllocReport worker_report;
  std::thread worker([&] {
    while (phase.load() != 1) std::this_thread::yield();
    NoAllocationScope scope;
    void* block = std::malloc(111);
    keep_alive(block);
    phase.store(2);
    while (phase.load() != 3) std::this_thread::yield();
    worker_report = scope.finish();
    std::free(block);
    phase.store(4);
  });
  NoAllocationScope scope;
  phase.store(1);
  while (phase.load() != 2) std::this_thread::yield();
  void* block = std::malloc(222);
  keep_alive(block);
  phase.store(3);
  while (phase.load() != 4) std::this_thread::yield();
  const bool eigen_forbidden_meanwhile = !Eigen::internal::is_malloc_allowed();
  const AllocReport& report = scope.finish();
  worker.join();
  std::free(block);

  REQUIRE(report.violation_count() == 1);
  CHECK(report.recorded()[0].size == 222);
  REQUIRE(worker_report.violation_count() == 1);
  CHECK(worker_report.recorded()[0].size == 111);
  CHECK(eigen_forbidden_meanwhile);  // the worker's disarm kept Eigen's heap forbidden for us
  CHECK(Eigen::internal::is_malloc_allowed());
}

// ---- the Catch2 macros' failing side (hidden test cases, run in a child process) ----

// Hidden ([.]): each fails on purpose; the test below runs them in a child and checks how.
TEST_CASE("alloc guard macro must fail: REQUIRE", "[.][alloc_guard_must_fail]") {
  std::unique_ptr<char[]> block;  // freed when the failed REQUIRE unwinds
  MARVEL_REQUIRE_NO_ALLOCATIONS(block.reset(marvel_alloc_guard_selftest_allocate(1000)));
  FAIL("reached the code after a failed MARVEL_REQUIRE_NO_ALLOCATIONS");
}

TEST_CASE("alloc guard macro must fail: CHECK", "[.][alloc_guard_must_fail]") {
  std::unique_ptr<char[]> block;
  MARVEL_CHECK_NO_ALLOCATIONS(block.reset(marvel_alloc_guard_selftest_allocate(1000)));
  WARN("went on after a failed MARVEL_CHECK_NO_ALLOCATIONS");
}

TEST_CASE("alloc guard: the Catch2 macros fail an allocating test with the report",
          "[alloc_guard]") {
  const auto run_hidden = [](const char* name) {
    return run_in_child([name] {
      char program[] = "test_alloc_guard";
      char* argv[] = {program, const_cast<char*>(name), nullptr};
      ::execv("/proc/self/exe", argv);
      ::_exit(127);
    });
  };
  const ChildOutcome require = run_hidden("alloc guard macro must fail: REQUIRE");
  INFO(require.error_output);
  REQUIRE(WIFEXITED(require.status));
  CHECK(WEXITSTATUS(require.status) == 1);  // Catch2: the number of failed test cases
  CHECK(contains(require.error_output, "1 heap allocation"));
  CHECK(contains(require.error_output, "new[] of 1000 bytes"));
  CHECK(contains(require.error_output, "marvel_alloc_guard_selftest_allocate"));
  CHECK_FALSE(contains(require.error_output, "reached the code after"));

  const ChildOutcome check = run_hidden("alloc guard macro must fail: CHECK");
  INFO(check.error_output);
  REQUIRE(WIFEXITED(check.status));
  CHECK(WEXITSTATUS(check.status) == 1);
  CHECK(contains(check.error_output, "new[] of 1000 bytes"));
  CHECK(contains(check.error_output, "went on after a failed MARVEL_CHECK_NO_ALLOCATIONS"));
}

// ---- abort modes (in a forked child) ----

TEST_CASE("alloc guard: abort_on_violation prints size and stack, then aborts", "[alloc_guard]") {
  const ChildOutcome outcome = run_in_child([] {
    marvel::test::arm(Mode::abort_on_violation);
    char* block = marvel_alloc_guard_selftest_allocate(777);
    keep_alive(block);
    marvel::test::disarm();  // not reached
  });
  INFO(outcome.error_output);
  CHECK(aborted(outcome.status));
  CHECK(contains(outcome.error_output, "abort_on_violation"));
  CHECK(contains(outcome.error_output, "777 bytes"));
  CHECK(contains(outcome.error_output, "new[]"));
  CHECK(contains(outcome.error_output, "marvel_alloc_guard_selftest_allocate"));

  // Control: the same child without the allocation exits normally.
  const ChildOutcome control = run_in_child([] {
    marvel::test::arm(Mode::abort_on_violation);
    g_sink = 1.0;
    (void)marvel::test::disarm();
  });
  CHECK(WIFEXITED(control.status));
}

TEST_CASE("alloc guard: any other failed Eigen assertion while armed aborts", "[alloc_guard]") {
  const ChildOutcome outcome = run_in_child([] {
    NoAllocationScope scope;
    volatile Eigen::Index index = 7;
    const Eigen::Matrix4d m = Eigen::Matrix4d::Identity();
    g_sink = m(index, index);  // out of range: Eigen's index assertion
  });
  INFO(outcome.error_output);
  CHECK(aborted(outcome.status));
  CHECK(contains(outcome.error_output, "Eigen assertion failed"));
}
