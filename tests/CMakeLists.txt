# Test suites (Catch2 v2 under CTest), mirroring the source folders.
# Labels: unit (fast, also run under the sanitizer preset), integration (whole programs),
# check (source and layering checks), hil (virtual-machine bench), bench (benchmark smoke runs).
find_package(Catch2 2 REQUIRED)
include(Catch)

add_library(marvel_catch_main OBJECT catch_main.cpp)
target_link_libraries(marvel_catch_main PUBLIC Catch2::Catch2)

set(MARVEL_TEST_DATA_DIR "${MARVEL_SHARED_DATA_DIR}")

# marvel_test(<name> SOURCES ... [DEPS ...] [LABELS ...])
# One Catch2 executable; every TEST_CASE becomes a CTest test labelled LABELS (default unit).
function(marvel_test name)
  cmake_parse_arguments(ARG "" "" "SOURCES;DEPS;LABELS" ${ARGN})
  if(NOT ARG_LABELS)
    set(ARG_LABELS unit)
  endif()
  add_executable(${name} ${ARG_SOURCES} $<TARGET_OBJECTS:marvel_catch_main>)
  target_link_libraries(${name} PRIVATE Catch2::Catch2 ${ARG_DEPS})
  target_compile_definitions(${name} PRIVATE
    MARVEL_SHARED_DATA_DIR="${MARVEL_SHARED_DATA_DIR}"
    MARVEL_SOURCE_DIR="${PROJECT_SOURCE_DIR}"
    MARVEL_BINARY_DIR="${PROJECT_BINARY_DIR}")
  marvel_target_defaults(${name})
  # --warn NoTests: a CTest test whose name matches no test case fails instead of passing with
  # nothing run (a ';' in a TEST_CASE name splits it into two such names: use ',' there).
  catch_discover_tests(${name}
    TEST_PREFIX "${name}: "
    EXTRA_ARGS --warn NoTests
    PROPERTIES LABELS "${ARG_LABELS}" SKIP_RETURN_CODE 77)
endfunction()

# marvel_tour_test(<target> NAME <CTest name> SOURCES ... [PROGRAMS <targets>...] [DEPS ...])
# One Catch2 executable run as one CTest test (label integration) over the recorded tour that
# the marvel-render tour test renders (fixture marvel_tour; skipped, 77, without it). Each
# program target P is built first and named to the test as MARVEL_<P in capitals, '-' as '_'>
# _EXE (marvel -> MARVEL_EXE, marvel-console -> MARVEL_CONSOLE_EXE).
function(marvel_tour_test target)
  cmake_parse_arguments(ARG "" "NAME" "SOURCES;PROGRAMS;DEPS" ${ARGN})
  add_executable(${target} ${ARG_SOURCES} $<TARGET_OBJECTS:marvel_catch_main>)
  target_link_libraries(${target} PRIVATE Catch2::Catch2 marvel_run_program ${ARG_DEPS})
  target_compile_definitions(${target} PRIVATE
    MARVEL_SOURCE_DIR="${PROJECT_SOURCE_DIR}" MARVEL_BINARY_DIR="${PROJECT_BINARY_DIR}")
  foreach(program IN LISTS ARG_PROGRAMS)
    string(TOUPPER "${program}_EXE" define)
    string(REPLACE "-" "_" define "${define}")
    target_compile_definitions(${target} PRIVATE ${define}="$<TARGET_FILE:${program}>")
    add_dependencies(${target} ${program})
  endforeach()
  marvel_target_defaults(${target})
  add_test(NAME "${ARG_NAME}" COMMAND ${target})
  set_tests_properties("${ARG_NAME}" PROPERTIES
    LABELS integration TIMEOUT 900 SKIP_RETURN_CODE 77 FIXTURES_REQUIRED marvel_tour)
endfunction()

add_subdirectory(support)
add_subdirectory(fakes)
add_subdirectory(core)
add_subdirectory(hal)
add_subdirectory(drivers)
add_subdirectory(sim)
add_subdirectory(sim/world)
add_subdirectory(sim/sequence)
add_subdirectory(sim/devices)
add_subdirectory(boards)
add_subdirectory(firmware)
add_subdirectory(tools)
add_subdirectory(checks)
add_subdirectory(pipeline)
add_subdirectory(hil)
add_subdirectory(deploy)
