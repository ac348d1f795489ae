# Project-wide target helpers: warnings as errors, sanitizers, and the core's contract flags.

set(MARVEL_WARNINGS
    -Wall -Wextra -Wpedantic -Wconversion -Wshadow -Werror)

if(MARVEL_SANITIZE)
  add_compile_options(-fsanitize=address,undefined -fno-omit-frame-pointer -fno-sanitize-recover=all)
  add_link_options(-fsanitize=address,undefined)
  add_compile_definitions(MARVEL_SANITIZE=1)
endif()

# marvel_target_defaults(<target>): warnings as errors for a project target.
function(marvel_target_defaults target)
  target_compile_options(${target} PRIVATE ${MARVEL_WARNINGS})
endfunction()

# marvel_library(<name> SOURCES ... [PUBLIC_DEPS ...] [PRIVATE_DEPS ...] [INCLUDE_DIR dir])
function(marvel_library name)
  cmake_parse_arguments(ARG "" "INCLUDE_DIR" "SOURCES;PUBLIC_DEPS;PRIVATE_DEPS" ${ARGN})
  add_library(${name} STATIC ${ARG_SOURCES})
  if(NOT ARG_INCLUDE_DIR)
    set(ARG_INCLUDE_DIR "${CMAKE_CURRENT_SOURCE_DIR}/include")
  endif()
  target_include_directories(${name} PUBLIC "${ARG_INCLUDE_DIR}")
  target_link_libraries(${name} PUBLIC ${ARG_PUBLIC_DEPS} PRIVATE ${ARG_PRIVATE_DEPS})
  marvel_target_defaults(${name})
endfunction()

# marvel_executable(<name> SOURCES ... [DEPS ...])
function(marvel_executable name)
  cmake_parse_arguments(ARG "" "" "SOURCES;DEPS" ${ARGN})
  add_executable(${name} ${ARG_SOURCES})
  target_link_libraries(${name} PRIVATE ${ARG_DEPS})
  marvel_target_defaults(${name})
endfunction()
