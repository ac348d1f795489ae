# tests/support: test-only support libraries (the allocation guard) and their self-tests.

# marvel_alloc_guard: counts heap allocations and records those made on an armed thread (see
# alloc_guard.hpp; Catch2 macros in alloc_guard_catch.hpp). Link it to a test or bench executable:
#   target_link_libraries(my_test PRIVATE marvel_alloc_guard)
# Its interface link options make that enough:
#   -Wl,--undefined=marvel_alloc_guard_link_anchor  pulls the archive member with the replacement
#       operator new/delete and malloc family (or the ASan hooks), which nothing else references;
#   -rdynamic  exports the executable's symbols so dladdr can name stack frames.
marvel_library(marvel_alloc_guard
  SOURCES
    alloc_guard.cpp
    alloc_guard_hooks.cpp
  INCLUDE_DIR "${CMAKE_CURRENT_SOURCE_DIR}"
  PUBLIC_DEPS marvel_core)
target_link_options(marvel_alloc_guard INTERFACE
  "LINKER:--undefined=marvel_alloc_guard_link_anchor" -rdynamic)
# The hooks define malloc and friends: keep the compiler from treating them as builtins there.
set_source_files_properties(alloc_guard_hooks.cpp PROPERTIES COMPILE_OPTIONS -fno-builtin)

marvel_test(test_alloc_guard
  SOURCES test_alloc_guard.cpp
  DEPS marvel_alloc_guard Threads::Threads
  LABELS unit)

# marvel_run_program: header-only helpers: run a built program and capture its output
# (run_program.hpp), a service manager's notification socket (notify_socket.hpp).
add_library(marvel_run_program INTERFACE)
target_include_directories(marvel_run_program INTERFACE "${CMAKE_CURRENT_SOURCE_DIR}")
target_link_libraries(marvel_run_program INTERFACE Threads::Threads)

# marvel_turn_trials: header-only, the rendered robot-turning trials of the shipped scenes with
# the seeds every rotation test shares (turn_trials.hpp).
add_library(marvel_turn_trials INTERFACE)
target_include_directories(marvel_turn_trials INTERFACE "${CMAKE_CURRENT_SOURCE_DIR}")
target_link_libraries(marvel_turn_trials INTERFACE marvel_world)

# marvel_fnv1a: header-only, the FNV-1a fingerprints of the benchmarks' --hash modes (fnv1a.hpp).
add_library(marvel_fnv1a INTERFACE)
target_include_directories(marvel_fnv1a INTERFACE "${CMAKE_CURRENT_SOURCE_DIR}")
