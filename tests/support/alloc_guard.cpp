// The allocation guard's recorder: per-thread arming, violation records, Eigen hook, reports.
#include "alloc_guard.hpp"

#include <cxxabi.h>
#include <dlfcn.h>
#include <elf.h>
#include <execinfo.h>
#include <fcntl.h>
#include <link.h>
#include <malloc.h>
#include <sys/mman.h>
#include <sys/stat.h>
#include <unistd.h>

#include <algorithm>
#include <atomic>
#include <cstdlib>
#include <cstring>
#include <memory>
#include <mutex>
#include <new>
#include <string>
#include <string_view>
#include <vector>

#include "alloc_guard_internal.hpp"
#include "marvel/core/eigen.hpp"

namespace marvel::test {

namespace detail {

// The only writer of AllocReport's fields.
struct ReportWriter {
  static void add(AllocReport& report, const Violation& violation) noexcept {
    ++report.violation_count_;
    report.violation_bytes_ += violation.size;
    ++report.per_kind_[static_cast<std::size_t>(violation.kind)];
    if (report.recorded_count_ < kMaxRecordedViolations) {
      report.violations_[report.recorded_count_++] = violation;
    }
  }
  static void add_deallocation(AllocReport& report) noexcept { ++report.deallocation_count_; }
  static void reset(AllocReport& report) noexcept {
    // Field by field: the 5 KiB record buffer needs no clearing, only its count.
    report.violation_count_ = 0;
    report.violation_bytes_ = 0;
    report.deallocation_count_ = 0;
    report.recorded_count_ = 0;
    report.per_kind_.fill(0);
  }
};

}  // namespace detail

namespace {

using detail::Recorder;
using detail::ReportWriter;

// ---- process-wide state (constant-initialised: allocations happen before any constructor) ----

constinit std::atomic<std::uint64_t> g_allocations{0};
constinit std::atomic<std::uint64_t> g_deallocations{0};
constinit std::atomic<std::uint64_t> g_bytes{0};

// ---- per-thread state (constant-initialised, trivially destructible: no TLS init or exit) ----

struct ThreadState {
  Recorder* active = nullptr;  ///< Innermost armed recorder of this thread, or null.
  bool in_guard = false;       ///< Reentrancy guard: the guard's own work is never recorded.
  bool warmed = false;         ///< backtrace() already called once on this thread.
};

constinit thread_local ThreadState t_state{};
constinit thread_local Recorder t_default{};  // the recorder of arm()/disarm()

// ---- reading symbol tables (allocates: only while no thread records) ----

// The function symbols of one ELF file (its .symtab, which names static and anonymous-namespace
// functions that dladdr cannot see; .dynsym if stripped). Read-only mapping, owned.
class ElfSymbols {
 public:
  explicit ElfSymbols(const std::string& path) {
    const int fd = ::open(path.c_str(), O_RDONLY | O_CLOEXEC);
    if (fd < 0) return;
    struct stat info {};
    if (::fstat(fd, &info) == 0 && info.st_size > 0) {
      size_ = static_cast<std::size_t>(info.st_size);
      void* map = ::mmap(nullptr, size_, PROT_READ, MAP_PRIVATE, fd, 0);
      if (map != MAP_FAILED) map_ = static_cast<const unsigned char*>(map);
    }
    ::close(fd);
    if (map_ != nullptr) load();
  }
  ~ElfSymbols() {
    if (map_ != nullptr) ::munmap(const_cast<unsigned char*>(map_), size_);
  }
  ElfSymbols(const ElfSymbols&) = delete;
  ElfSymbols& operator=(const ElfSymbols&) = delete;

  // The function containing link-time address `vaddr`, or null; *start gets its address.
  const char* find(std::uintptr_t vaddr, std::uintptr_t* start) const {
    auto it = std::upper_bound(symbols_.begin(), symbols_.end(), vaddr,
                               [](std::uintptr_t a, const Symbol& s) { return a < s.start; });
    // A few candidates back: aliases and nested symbols share or overlap ranges.
    for (int tries = 0; it != symbols_.begin() && tries < 8; ++tries) {
      --it;
      if (vaddr < it->start + it->size) {
        *start = it->start;
        return it->name;
      }
    }
    return nullptr;
  }

  // Calls f(link_start, size, name) for every function symbol.
  template <class F>
  void for_each(F f) const {
    for (const Symbol& s : symbols_) f(s.start, s.size, s.name);
  }

 private:
  struct Symbol {
    std::uintptr_t start;
    std::uintptr_t size;
    const char* name;
  };

  bool in_file(std::size_t offset, std::size_t length) const {
    return offset <= size_ && length <= size_ - offset;
  }

  void load() {
    if (!in_file(0, sizeof(Elf64_Ehdr))) return;
    Elf64_Ehdr header;
    std::memcpy(&header, map_, sizeof header);
    if (std::memcmp(header.e_ident, ELFMAG, SELFMAG) != 0 ||
        header.e_ident[EI_CLASS] != ELFCLASS64 || header.e_shentsize != sizeof(Elf64_Shdr) ||
        !in_file(header.e_shoff, std::size_t{header.e_shnum} * sizeof(Elf64_Shdr))) {
      return;
    }
    const auto section = [&](std::size_t i) {
      Elf64_Shdr s;
      std::memcpy(&s, map_ + header.e_shoff + i * sizeof(Elf64_Shdr), sizeof s);
      return s;
    };
    for (const Elf64_Word wanted : {Elf64_Word{SHT_SYMTAB}, Elf64_Word{SHT_DYNSYM}}) {
      for (std::size_t i = 0; i < header.e_shnum; ++i) {
        const Elf64_Shdr table = section(i);
        if (table.sh_type != wanted || table.sh_link >= header.e_shnum) continue;
        const Elf64_Shdr strings = section(table.sh_link);
        if (!in_file(table.sh_offset, table.sh_size) ||
            !in_file(strings.sh_offset, strings.sh_size) || strings.sh_size == 0) {
          continue;
        }
        const char* names = reinterpret_cast<const char*>(map_ + strings.sh_offset);
        if (names[strings.sh_size - 1] != '\0') continue;  // unterminated: not trusted
        const std::size_t count = table.sh_size / sizeof(Elf64_Sym);
        for (std::size_t k = 0; k < count; ++k) {
          Elf64_Sym sym;
          std::memcpy(&sym, map_ + table.sh_offset + k * sizeof(Elf64_Sym), sizeof sym);
          if (ELF64_ST_TYPE(sym.st_info) != STT_FUNC || sym.st_shndx == SHN_UNDEF ||
              sym.st_value == 0 || sym.st_size == 0 || sym.st_name >= strings.sh_size) {
            continue;
          }
          symbols_.push_back(Symbol{sym.st_value, sym.st_size, names + sym.st_name});
        }
      }
      if (!symbols_.empty()) break;
    }
    std::sort(symbols_.begin(), symbols_.end(),
              [](const Symbol& a, const Symbol& b) { return a.start < b.start; });
  }

  const unsigned char* map_ = nullptr;
  std::size_t size_ = 0;
  std::vector<Symbol> symbols_;
};

// The loaded object containing an address: its file, load bias and loaded extent.
struct LoadedObject {
  std::string path;
  std::uintptr_t bias = 0;
  std::uintptr_t begin = 0;  ///< Lowest address of its PT_LOAD segments.
  std::uintptr_t end = 0;    ///< One past the highest.
  bool found = false;
};

LoadedObject object_of(std::uintptr_t pc) {
  struct Search {
    std::uintptr_t pc;
    LoadedObject object;
  } search{pc, {}};
  dl_iterate_phdr(
      [](dl_phdr_info* info, std::size_t, void* data) -> int {
        auto* s = static_cast<Search*>(data);
        std::uintptr_t low = UINTPTR_MAX;
        std::uintptr_t high = 0;
        bool contains_pc = false;
        for (ElfW(Half) i = 0; i < info->dlpi_phnum; ++i) {
          const ElfW(Phdr)& ph = info->dlpi_phdr[i];
          if (ph.p_type != PT_LOAD) continue;
          const std::uintptr_t begin = info->dlpi_addr + ph.p_vaddr;
          low = std::min(low, begin);
          high = std::max<std::uintptr_t>(high, begin + ph.p_memsz);
          contains_pc = contains_pc || (s->pc >= begin && s->pc < begin + ph.p_memsz);
        }
        if (!contains_pc) return 0;
        const bool main_program = info->dlpi_name == nullptr || info->dlpi_name[0] == '\0';
        s->object.path = main_program ? "/proc/self/exe" : info->dlpi_name;
        s->object.bias = info->dlpi_addr;
        s->object.begin = low;
        s->object.end = high;
        s->object.found = true;
        return 1;
      },
      &search);
  return search.object;
}

// ---- allocation entry points, to find the kind and the end of the guard's frames ----

struct EntryRange {
  std::uintptr_t begin = 0;
  std::uintptr_t end = 0;
  AllocKind kind = AllocKind::unknown;
};

constexpr std::size_t kMaxEntries = 64;
constinit std::array<EntryRange, kMaxEntries> g_entries{};
constinit std::atomic<std::size_t> g_entry_count{0};  // release-published after filling
// The allocator's own object (libasan under the sanitizer backend; none for the replacement,
// whose allocator entry points live in the executable): its frames belong to the allocator.
constinit std::uintptr_t g_allocator_begin = 0;
constinit std::uintptr_t g_allocator_end = 0;

template <class Fn>
std::uintptr_t address_of(Fn* fn) noexcept {
  return reinterpret_cast<std::uintptr_t>(fn);
}

// Appends the function starting at `address` if the dynamic symbol table knows its extent (the
// executable's symbols are exported by -rdynamic, a link option of marvel_alloc_guard).
void add_entry(std::size_t& n, std::uintptr_t address, AllocKind kind) noexcept {
  if (n == kMaxEntries || address == 0) return;
  Dl_info info{};
  void* symbol_entry = nullptr;
  if (dladdr1(reinterpret_cast<void*>(address), &info, &symbol_entry, RTLD_DL_SYMENT) == 0 ||
      symbol_entry == nullptr || info.dli_saddr == nullptr) {
    return;
  }
  const auto* symbol = static_cast<const ElfW(Sym)*>(symbol_entry);
  if (symbol->st_size == 0) return;
  const auto begin = reinterpret_cast<std::uintptr_t>(info.dli_saddr);
  g_entries[n++] = EntryRange{begin, begin + symbol->st_size, kind};
}

// The kind of an allocation entry point named `name` (as in a symbol table, with or without
// the sanitizer's __interceptor_ prefix and a compiler clone suffix such as .part.0).
AllocKind entry_kind(std::string_view name) noexcept {
  for (const std::string_view prefix : {"___interceptor_", "__interceptor_"}) {
    if (name.starts_with(prefix)) {
      name.remove_prefix(prefix.size());
      break;
    }
  }
  name = name.substr(0, name.find('.'));
  struct Named {
    std::string_view name;
    AllocKind kind;
  };
  static constexpr std::array<Named, 17> kNames{{
      {"_Znwm", AllocKind::operator_new},
      {"_Znam", AllocKind::operator_new_array},
      {"_ZnwmRKSt9nothrow_t", AllocKind::operator_new_nothrow},
      {"_ZnamRKSt9nothrow_t", AllocKind::operator_new_array_nothrow},
      {"_ZnwmSt11align_val_t", AllocKind::operator_new_aligned},
      {"_ZnamSt11align_val_t", AllocKind::operator_new_array_aligned},
      {"_ZnwmSt11align_val_tRKSt9nothrow_t", AllocKind::operator_new_aligned_nothrow},
      {"_ZnamSt11align_val_tRKSt9nothrow_t", AllocKind::operator_new_array_aligned_nothrow},
      {"malloc", AllocKind::malloc},
      {"calloc", AllocKind::calloc},
      {"realloc", AllocKind::realloc},
      {"reallocarray", AllocKind::reallocarray},
      {"aligned_alloc", AllocKind::aligned_alloc},
      {"posix_memalign", AllocKind::posix_memalign},
      {"memalign", AllocKind::memalign},
      {"valloc", AllocKind::valloc},
      {"pvalloc", AllocKind::pvalloc},
  }};
  for (const Named& entry : kNames) {
    if (entry.name == name) return entry.kind;
  }
  return AllocKind::unknown;
}

// Sanitizer backend: the allocator's extent, and its entry points from its full symbol table,
// including compiler clones (__interceptor_realloc.part.0) that the dynamic table lacks.
void add_allocator_object(std::size_t& n) {
  const LoadedObject object = object_of(address_of(&::malloc));
  if (!object.found || object.path == "/proc/self/exe") return;
  g_allocator_begin = object.begin;
  g_allocator_end = object.end;
  const ElfSymbols symbols(object.path);
  symbols.for_each([&](std::uintptr_t start, std::uintptr_t size, const char* name) {
    const AllocKind kind = entry_kind(name);
    if (kind == AllocKind::unknown || n == kMaxEntries) return;
    g_entries[n++] = EntryRange{start + object.bias, start + object.bias + size, kind};
  });
}

// Runs once, before any thread is armed (so it may allocate).
void build_entry_table() {
  std::size_t n = 0;
  add_entry(n, address_of(static_cast<void* (*)(std::size_t)>(&::operator new)),
            AllocKind::operator_new);
  add_entry(n, address_of(static_cast<void* (*)(std::size_t)>(&::operator new[])),
            AllocKind::operator_new_array);
  add_entry(n,
            address_of(static_cast<void* (*)(std::size_t, const std::nothrow_t&) noexcept>(
                &::operator new)),
            AllocKind::operator_new_nothrow);
  add_entry(n,
            address_of(static_cast<void* (*)(std::size_t, const std::nothrow_t&) noexcept>(
                &::operator new[])),
            AllocKind::operator_new_array_nothrow);
  add_entry(n, address_of(static_cast<void* (*)(std::size_t, std::align_val_t)>(&::operator new)),
            AllocKind::operator_new_aligned);
  add_entry(n, address_of(static_cast<void* (*)(std::size_t, std::align_val_t)>(&::operator new[])),
            AllocKind::operator_new_array_aligned);
  add_entry(
      n,
      address_of(
          static_cast<void* (*)(std::size_t, std::align_val_t, const std::nothrow_t&) noexcept>(
              &::operator new)),
      AllocKind::operator_new_aligned_nothrow);
  add_entry(
      n,
      address_of(
          static_cast<void* (*)(std::size_t, std::align_val_t, const std::nothrow_t&) noexcept>(
              &::operator new[])),
      AllocKind::operator_new_array_aligned_nothrow);
  add_entry(n, address_of(&::malloc), AllocKind::malloc);
  add_entry(n, address_of(&::calloc), AllocKind::calloc);
  add_entry(n, address_of(&::realloc), AllocKind::realloc);
  add_entry(n, address_of(&::reallocarray), AllocKind::reallocarray);
  add_entry(n, address_of(&::aligned_alloc), AllocKind::aligned_alloc);
  add_entry(n, address_of(&::posix_memalign), AllocKind::posix_memalign);
  add_entry(n, address_of(&::memalign), AllocKind::memalign);
  add_entry(n, address_of(&::valloc), AllocKind::valloc);
  add_entry(n, address_of(&::pvalloc), AllocKind::pvalloc);
  add_entry(n, address_of(&core::eigen_assert_failed), AllocKind::eigen);
  if (detail::backend_kind() == Backend::sanitizer_hooks) add_allocator_object(n);
  g_entry_count.store(n, std::memory_order_release);
}

// Sets violation.skip past the guard's and the allocator's frames, and, if the kind is unknown
// (sanitizer hooks), takes it from the outermost allocation entry point among them.
// `caller` is the return address into the function that called the guard (an operator new,
// malloc, the ASan hook or the Eigen handler). Allocation-free.
void classify(Violation& violation, const void* caller) noexcept {
  const std::size_t entries = g_entry_count.load(std::memory_order_acquire);
  const std::size_t limit = std::min<std::size_t>(violation.frame_count, 16);
  std::size_t skip = std::min<std::size_t>(violation.frame_count, 2);
  for (std::size_t i = 0; i < limit; ++i) {
    if (violation.frames[i] == caller) {
      skip = i + 1;
      break;
    }
  }
  // Then every frame inside the allocator or an entry point, up to the first one outside.
  AllocKind found = AllocKind::unknown;
  for (; skip < limit; ++skip) {
    const std::uintptr_t pc = reinterpret_cast<std::uintptr_t>(violation.frames[skip]) - 1;
    bool inside = pc >= g_allocator_begin && pc < g_allocator_end;
    for (std::size_t e = 0; e < entries; ++e) {
      if (pc >= g_entries[e].begin && pc < g_entries[e].end) {
        inside = true;
        found = g_entries[e].kind;
      }
    }
    if (!inside) break;
  }
  violation.skip = static_cast<std::uint32_t>(skip);
  if (violation.kind == AllocKind::unknown) violation.kind = found;
}

// ---- printing without allocating (abort mode, failed Eigen assertions) ----

void write_text(const char* text) noexcept {
  std::size_t left = std::strlen(text);
  while (left > 0) {
    const ssize_t written = ::write(STDERR_FILENO, text, left);
    if (written <= 0) return;
    text += written;
    left -= static_cast<std::size_t>(written);
  }
}

void write_number(std::uint64_t value) noexcept {
  char digits[24];
  std::size_t n = 0;
  do {
    digits[n++] = static_cast<char>('0' + value % 10);
    value /= 10;
  } while (value != 0);
  char text[24];
  for (std::size_t i = 0; i < n; ++i) text[i] = digits[n - 1 - i];
  text[n] = '\0';
  write_text(text);
}

[[noreturn]] void abort_on(const Violation& violation) noexcept {
  write_text("\nmarvel alloc guard: heap allocation on a thread armed with abort_on_violation\n");
  write_text("  kind: ");
  write_text(to_string(violation.kind));
  write_text("\n  size: ");
  write_number(violation.size);
  write_text(" bytes\n  stack (innermost first):\n");
  const std::uint32_t skip = std::min(violation.skip, violation.frame_count);
  backtrace_symbols_fd(violation.frames.data() + skip,
                       static_cast<int>(violation.frame_count - skip), STDERR_FILENO);
  std::abort();
}

// ---- recording ----

// Records `violation` in every armed recorder of this thread. Runs with in_guard set.
// `caller`: __builtin_return_address(0) of the noinline function this is inlined into.
[[gnu::always_inline]] inline void record(AllocKind kind, std::size_t size, std::size_t alignment,
                                          const void* caller) noexcept {
  ThreadState& state = t_state;
  state.in_guard = true;
  Violation violation;
  violation.kind = kind;
  violation.size = size;
  violation.alignment = alignment;
  const int frames = ::backtrace(violation.frames.data(), static_cast<int>(kMaxStackFrames));
  violation.frame_count = frames > 0 ? static_cast<std::uint32_t>(frames) : 0;
  classify(violation, caller);
  bool abort_now = false;
  for (Recorder* recorder = state.active; recorder != nullptr; recorder = recorder->previous) {
    ReportWriter::add(recorder->report, violation);
    abort_now = abort_now || recorder->mode == Mode::abort_on_violation;
  }
  if (abort_now) abort_on(violation);
  state.in_guard = false;
}

// An `eigen` violation (from the Eigen assert handler); noinline, like on_allocation, so that
// its return address marks the end of the guard's frames.
[[gnu::noinline]] void on_eigen_violation() noexcept {
  record(AllocKind::eigen, 0, 0, __builtin_return_address(0));
}

// ---- Eigen: runtime no-malloc and the assert handler, shared by every armed recorder ----

constinit std::mutex g_eigen_mutex;
constinit std::size_t g_eigen_users = 0;    // linked recorders, all threads (under the mutex)
constinit bool g_eigen_was_allowed = true;  // Eigen's flag before the first arming
constinit std::atomic<core::EigenAssertHandler> g_previous_handler{nullptr};
constinit std::atomic<bool> g_forbidden_before{false};

constexpr std::string_view kEigenHeapForbidden = "heap allocation is forbidden";

// Installed while any thread is armed; runs on the thread whose Eigen assertion failed.
void eigen_assert_handler(const char* expression, const char* file, int line) {
  const bool heap_check =
      expression != nullptr &&
      std::string_view(expression).find(kEigenHeapForbidden) != std::string_view::npos;
  const core::EigenAssertHandler previous = g_previous_handler.load();
  if (heap_check) {
    if (t_state.active != nullptr && !t_state.in_guard) {
      on_eigen_violation();
      asm volatile("" ::: "memory");  // no tail call: this frame is the one skip counts
      return;  // let Eigen allocate: the code under test continues, the report tells
    }
    // Not armed here (another thread is): allowed, unless Eigen's heap was already forbidden
    // before the guard, in which case the previous handler decides.
    if (!g_forbidden_before.load()) return;
    if (previous != nullptr) {
      previous(expression, file, line);
      return;
    }
  } else if (previous != nullptr) {
    previous(expression, file, line);
    return;
  }
  write_text("\nmarvel alloc guard: Eigen assertion failed: ");
  write_text(expression != nullptr ? expression : "?");
  write_text("\n  at ");
  write_text(file != nullptr ? file : "?");
  write_text(":");
  write_number(static_cast<std::uint64_t>(line < 0 ? 0 : line));
  write_text("\n");
  std::abort();
}

void eigen_acquire() noexcept {
  const std::lock_guard lock(g_eigen_mutex);
  if (g_eigen_users++ != 0) return;
  g_eigen_was_allowed = Eigen::internal::is_malloc_allowed();
  g_forbidden_before.store(!g_eigen_was_allowed);
  Eigen::internal::set_is_malloc_allowed(false);
  g_previous_handler.store(core::set_eigen_assert_handler(&eigen_assert_handler));
}

void eigen_release() noexcept {
  const std::lock_guard lock(g_eigen_mutex);
  if (g_eigen_users == 0 || --g_eigen_users != 0) return;
  core::set_eigen_assert_handler(g_previous_handler.load());
  Eigen::internal::set_is_malloc_allowed(g_eigen_was_allowed);
}

// ---- arming ----

// Whether one malloc and one operator new are both counted. Call with in_guard set.
bool probe_backend() noexcept {
  const std::uint64_t before_malloc = g_allocations.load();
  void* block = std::malloc(8);
  keep_alive(block);
  std::free(block);
  const std::uint64_t after_malloc = g_allocations.load();
  int* object = new int(1);
  keep_alive(object);
  delete object;
  const std::uint64_t after_new = g_allocations.load();
  return after_malloc > before_malloc && after_new > after_malloc;
}

std::once_flag g_setup_once;

// Once per process: hooks, entry table, liveness probe. Once per thread: warm up backtrace()
// (its first call loads libgcc_s, which allocates). Runs with in_guard set, so an enclosing
// armed scope does not record the guard's own allocations.
void prepare_thread() noexcept {
  ThreadState& state = t_state;
  const bool was_in_guard = state.in_guard;
  state.in_guard = true;
  std::call_once(g_setup_once, [] {
    detail::install_backend();
    build_entry_table();
    if (!probe_backend()) {
      write_text(
          "\nmarvel alloc guard: the allocation hooks are not active (malloc/new not counted);"
          " link the executable with the marvel_alloc_guard target\n");
      std::abort();
    }
  });
  if (!state.warmed) {
    void* frames[4];
    keep_alive(frames);
    (void)::backtrace(frames, 4);
    state.warmed = true;
  }
  state.in_guard = was_in_guard;
}

void link(Recorder& recorder, Mode mode) noexcept {
  prepare_thread();
  ReportWriter::reset(recorder.report);
  recorder.mode = mode;
  eigen_acquire();
  recorder.previous = t_state.active;
  t_state.active = &recorder;
  recorder.linked = true;
}

void unlink(Recorder& recorder) noexcept {
  if (!recorder.linked) return;
  for (Recorder** slot = &t_state.active; *slot != nullptr; slot = &(*slot)->previous) {
    if (*slot == &recorder) {
      *slot = recorder.previous;
      break;
    }
  }
  recorder.previous = nullptr;
  recorder.linked = false;
  eigen_release();
}

// ---- symbolising (after disarm; allocates) ----

std::string demangle(const char* name) {
  int status = 0;
  char* demangled = abi::__cxa_demangle(name, nullptr, nullptr, &status);
  if (status != 0 || demangled == nullptr) return name;
  std::string result(demangled);
  std::free(demangled);
  return result;
}

std::string base_name(std::string_view path) {
  const std::size_t slash = path.rfind('/');
  return std::string(slash == std::string_view::npos ? path : path.substr(slash + 1));
}

std::string hex(std::uintptr_t value) {
  static constexpr char kDigits[] = "0123456789abcdef";
  std::string text;
  do {
    text.insert(text.begin(), kDigits[value & 0xf]);
    value >>= 4;
  } while (value != 0);
  return "0x" + text;
}

// Symbolises return addresses, caching each module's symbol table.
class Symboliser {
 public:
  std::string frame(void* address) {
    const std::uintptr_t pc = reinterpret_cast<std::uintptr_t>(address) - 1;  // the call itself
    std::string name;
    std::uintptr_t start = 0;
    std::string object_name;
    Dl_info info{};
    if (dladdr(reinterpret_cast<void*>(pc), &info) != 0) {
      if (info.dli_fname != nullptr) object_name = base_name(info.dli_fname);
      if (info.dli_sname != nullptr && info.dli_saddr != nullptr) {
        name = demangle(info.dli_sname);
        start = reinterpret_cast<std::uintptr_t>(info.dli_saddr);
      }
    }
    if (name.empty()) {
      const LoadedObject m = object_of(pc);
      if (m.found) {
        if (object_name.empty() || m.path == "/proc/self/exe") {
          object_name = m.path == "/proc/self/exe" ? executable_name() : base_name(m.path);
        }
        std::uintptr_t link_start = 0;
        if (const char* symbol = symbols(m.path).find(pc - m.bias, &link_start)) {
          name = demangle(symbol);
          start = link_start + m.bias;
        }
      }
    }
    constexpr std::size_t kMaxName = 160;
    if (name.size() > kMaxName) name = name.substr(0, kMaxName) + "...";
    std::string text = name.empty() ? "?? " + hex(pc + 1) : name + "+" + hex(pc + 1 - start);
    if (!object_name.empty()) text += " [" + object_name + "]";
    return text;
  }

 private:
  const ElfSymbols& symbols(const std::string& path) {
    for (const auto& [p, table] : tables_) {
      if (p == path) return *table;
    }
    tables_.emplace_back(path, std::make_unique<ElfSymbols>(path));
    return *tables_.back().second;
  }

  static std::string executable_name() {
    char buffer[4096];
    const ssize_t n = ::readlink("/proc/self/exe", buffer, sizeof buffer - 1);
    if (n <= 0) return "exe";
    return base_name(std::string_view(buffer, static_cast<std::size_t>(n)));
  }

  std::vector<std::pair<std::string, std::unique_ptr<ElfSymbols>>> tables_;
};

std::string stack_hint(const Violation& violation, std::size_t max_frames, Symboliser& symbols,
                       const char* indent) {
  std::string text;
  std::size_t shown = 0;
  const std::uint32_t skip = std::min(violation.skip, violation.frame_count);
  for (std::uint32_t i = skip; i < violation.frame_count && shown < max_frames; ++i, ++shown) {
    text += indent;
    text += "at ";
    text += symbols.frame(violation.frames[i]);
    text += '\n';
  }
  if (shown == 0) text += std::string(indent) + "(no stack)\n";
  return text;
}

}  // namespace

// ---- public API ----

const char* to_string(AllocKind kind) noexcept {
  switch (kind) {
    case AllocKind::unknown: return "unknown";
    case AllocKind::operator_new: return "new";
    case AllocKind::operator_new_array: return "new[]";
    case AllocKind::operator_new_nothrow: return "new(nothrow)";
    case AllocKind::operator_new_array_nothrow: return "new[](nothrow)";
    case AllocKind::operator_new_aligned: return "new(align)";
    case AllocKind::operator_new_array_aligned: return "new[](align)";
    case AllocKind::operator_new_aligned_nothrow: return "new(align,nothrow)";
    case AllocKind::operator_new_array_aligned_nothrow: return "new[](align,nothrow)";
    case AllocKind::malloc: return "malloc";
    case AllocKind::calloc: return "calloc";
    case AllocKind::realloc: return "realloc";
    case AllocKind::reallocarray: return "reallocarray";
    case AllocKind::aligned_alloc: return "aligned_alloc";
    case AllocKind::posix_memalign: return "posix_memalign";
    case AllocKind::memalign: return "memalign";
    case AllocKind::valloc: return "valloc";
    case AllocKind::pvalloc: return "pvalloc";
    case AllocKind::eigen: return "eigen";
  }
  return "?";
}

Backend backend() noexcept { return detail::backend_kind(); }

std::string stack_hint(const Violation& violation, std::size_t max_frames) {
  Symboliser symbols;
  return stack_hint(violation, max_frames, symbols, "");
}

std::string AllocReport::describe(std::size_t max_frames_per_violation) const {
  if (clean()) return "no heap allocation while armed";
  std::string text = std::to_string(violation_count_) + " heap allocation(s) of " +
                     std::to_string(violation_bytes_) +
                     " bytes in total while the allocation guard was armed on this thread";
  if (recorded_count_ < violation_count_) {
    text += " (first " + std::to_string(recorded_count_) + " recorded)";
  }
  text += ":\n";
  Symboliser symbols;
  for (std::size_t i = 0; i < recorded_count_; ++i) {
    const Violation& v = violations_[i];
    text += "  #" + std::to_string(i + 1) + " " + to_string(v.kind);
    if (v.kind == AllocKind::eigen) {
      text += " (Eigen heap allocation while forbidden)\n";
    } else {
      text += " of " + std::to_string(v.size) + " bytes";
      if (v.alignment != 0) text += " aligned to " + std::to_string(v.alignment);
      text += "\n";
    }
    text += stack_hint(v, max_frames_per_violation, symbols, "      ");
  }
  return text;
}

NoAllocationScope::NoAllocationScope(Mode mode) noexcept { link(recorder_, mode); }

NoAllocationScope::~NoAllocationScope() { unlink(recorder_); }

const AllocReport& NoAllocationScope::finish() noexcept {
  unlink(recorder_);
  return recorder_.report;
}

void arm(Mode mode) noexcept {
  unlink(t_default);
  link(t_default, mode);
}

AllocReport disarm() noexcept {
  if (!t_default.linked) return AllocReport{};
  unlink(t_default);
  return t_default.report;
}

bool is_armed() noexcept { return t_state.active != nullptr; }

AllocTotals totals() noexcept {
  return AllocTotals{g_allocations.load(std::memory_order_relaxed),
                     g_deallocations.load(std::memory_order_relaxed),
                     g_bytes.load(std::memory_order_relaxed)};
}

bool backend_is_live() noexcept {
  ThreadState& state = t_state;
  const bool was_in_guard = state.in_guard;
  state.in_guard = true;
  detail::install_backend();
  const bool live = probe_backend();
  state.in_guard = was_in_guard;
  return live;
}

namespace detail {

[[gnu::noinline]] void on_allocation(AllocKind kind, std::size_t size,
                                     std::size_t alignment) noexcept {
  g_allocations.fetch_add(1, std::memory_order_relaxed);
  g_bytes.fetch_add(size, std::memory_order_relaxed);
  const ThreadState& state = t_state;
  if (state.active == nullptr || state.in_guard) return;
  record(kind, size, alignment, __builtin_return_address(0));
}

void on_deallocation() noexcept {
  g_deallocations.fetch_add(1, std::memory_order_relaxed);
  ThreadState& state = t_state;
  if (state.active == nullptr || state.in_guard) return;
  for (Recorder* recorder = state.active; recorder != nullptr; recorder = recorder->previous) {
    ReportWriter::add_deallocation(recorder->report);
  }
}

}  // namespace detail

}  // namespace marvel::test
