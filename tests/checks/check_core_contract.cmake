# Checks the core's contract: no OS/I-O/heap-owning headers in core sources, core compiled with
# -fno-exceptions -fno-rtti, and no undefined symbol in libmarvel_core.a outside a short list of
# freestanding ones (no malloc/new, no throw, no stdio, no system calls).
# Run: cmake -DSOURCE_DIR=... -DBINARY_DIR=... -DCORE_LIB=... -DNM=... -P check_core_contract.cmake
cmake_minimum_required(VERSION 3.25)

set(failures "")

# 1. Forbidden headers.
set(forbidden_headers
  cstdio stdio.h iostream istream ostream fstream sstream iomanip streambuf print format
  unistd.h fcntl.h poll.h termios.h dirent.h dlfcn.h pthread.h signal.h csignal time.h ctime
  thread mutex condition_variable future shared_mutex semaphore stop_token chrono
  filesystem string vector list deque map set unordered_map unordered_set forward_list
  memory memory_resource functional any regex locale stdexcept exception typeinfo
  cstdlib stdlib.h malloc.h)
include("${CMAKE_CURRENT_LIST_DIR}/project_files.cmake")
marvel_project_files(core_files "${SOURCE_DIR}" "core/*.hpp" "core/*.cpp" "core/*.h")
list(LENGTH core_files n_files)
if(n_files EQUAL 0)
  string(APPEND failures "no core sources found under ${SOURCE_DIR}/core\n")
endif()
foreach(f IN LISTS core_files)
  file(STRINGS "${f}" lines REGEX "^[ \t]*#[ \t]*include")
  foreach(line IN LISTS lines)
    foreach(h IN LISTS forbidden_headers)
      if(line MATCHES "[<\"]${h}[>\"]" OR line MATCHES "[<\"]sys/" OR line MATCHES "[<\"]linux/")
        file(RELATIVE_PATH rel "${SOURCE_DIR}" "${f}")
        string(APPEND failures "${rel}: forbidden include in core: ${line}\n")
        break()
      endif()
    endforeach()
    if(line MATCHES "<Eigen/" AND NOT f MATCHES "core/include/marvel/core/eigen.hpp$")
      file(RELATIVE_PATH rel "${SOURCE_DIR}" "${f}")
      string(APPEND failures "${rel}: include Eigen through marvel/core/eigen.hpp: ${line}\n")
    endif()
  endforeach()
  file(STRINGS "${f}" throws REGEX "(^|[^a-z_])(throw|try|catch|typeid|dynamic_cast)[ \t(;{]")
  foreach(line IN LISTS throws)
    if(NOT line MATCHES "^[ \t]*//")
      file(RELATIVE_PATH rel "${SOURCE_DIR}" "${f}")
      string(APPEND failures "${rel}: exceptions/RTTI in core: ${line}\n")
    endif()
  endforeach()
endforeach()

# 2. Compile flags of every core translation unit.
file(READ "${BINARY_DIR}/compile_commands.json" commands)
string(JSON n_entries LENGTH "${commands}")
math(EXPR last "${n_entries} - 1")
set(n_core 0)
foreach(i RANGE ${last})
  string(JSON file GET "${commands}" ${i} file)
  if(file MATCHES "/core/src/.*\\.cpp$")
    math(EXPR n_core "${n_core} + 1")
    string(JSON cmd GET "${commands}" ${i} command)
    foreach(flag -fno-exceptions -fno-rtti)
      if(NOT cmd MATCHES " ${flag}( |$)")
        string(APPEND failures "${file}: compiled without ${flag}\n")
      endif()
    endforeach()
  endif()
endforeach()
if(n_core EQUAL 0)
  string(APPEND failures "no core translation unit in compile_commands.json\n")
endif()

# 3. Undefined symbols of the core library.
execute_process(COMMAND "${NM}" --undefined-only --no-sort "${CORE_LIB}"
                OUTPUT_VARIABLE undefined RESULT_VARIABLE rc)
execute_process(COMMAND "${NM}" --defined-only --no-sort "${CORE_LIB}"
                OUTPUT_VARIABLE defined RESULT_VARIABLE rc2)
if(NOT rc EQUAL 0 OR NOT rc2 EQUAL 0)
  string(APPEND failures "nm failed on ${CORE_LIB}\n")
endif()
string(REGEX MATCHALL "[^\n]+" defined_lines "${defined}")
set(defined_syms "")
foreach(line IN LISTS defined_lines)
  if(line MATCHES "^[0-9a-fA-F]+ [A-Za-z] (.+)$")
    list(APPEND defined_syms "${CMAKE_MATCH_1}")
  endif()
endforeach()
set(allowed
  memcpy memmove memset memcmp abort __stack_chk_fail __cxa_pure_virtual __cxa_guard_acquire
  __cxa_guard_release __cxa_guard_abort __cxa_atexit __dso_handle _GLOBAL_OFFSET_TABLE_
  sqrt sqrtf sin sinf cos cosf tan atan atan2 atan2f asin acos exp expf log logf log2 pow powf
  hypot hypotf fabs floor floorf ceil ceilf round roundf lround fmod fmodf remainder
  sincos sincosf cbrt trunc nearbyint lrint tanf atanf asinf acosf lroundf lrintf truncf expm1
  log10 log1p exp2 fmin fmax fminf fmaxf copysign copysignf nearbyintf)
string(REGEX MATCHALL "[^\n]+" undefined_lines "${undefined}")
set(bad "")
foreach(line IN LISTS undefined_lines)
  if(line MATCHES "^[ \t]*[Uw] (.+)$")
    set(sym "${CMAKE_MATCH_1}")
    if(sym IN_LIST defined_syms OR sym IN_LIST allowed)
      continue()
    endif()
    if(sym MATCHES "^__(asan|ubsan|sanitizer|lsan)_" OR sym MATCHES "^_ZN6marvel4core")
      continue()
    endif()
    list(APPEND bad "${sym}")
  endif()
endforeach()
list(REMOVE_DUPLICATES bad)
foreach(sym IN LISTS bad)
  string(APPEND failures "libmarvel_core.a needs forbidden symbol: ${sym}\n")
endforeach()

if(failures)
  message(FATAL_ERROR "core contract violated:\n${failures}")
endif()
list(LENGTH core_files nf)
message(STATUS "core contract holds: ${nf} files scanned, ${n_core} translation units checked")
