# MARVEL firmware: room recognition from stereo vision (Braunegg 1990), as robot firmware.
cmake_minimum_required(VERSION 3.25)
project(marvel VERSION 0.1.0 DESCRIPTION "MARVEL robot firmware" LANGUAGES CXX)

if(NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
  set(CMAKE_BUILD_TYPE Release CACHE STRING "Build type" FORCE)
endif()

set(CMAKE_CXX_STANDARD 23)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
set(CMAKE_EXPORT_COMPILE_COMMANDS ON)

option(MARVEL_SANITIZE "Build with AddressSanitizer and UndefinedBehaviorSanitizer" OFF)
option(MARVEL_BUILD_TESTS "Build the test suites" ON)
option(MARVEL_BUILD_BENCHMARKS "Build the benchmarks" ON)

list(APPEND CMAKE_MODULE_PATH "${CMAKE_CURRENT_SOURCE_DIR}/tools/cmake")
include(MarvelTargets)

find_package(Eigen3 3.4 REQUIRED NO_MODULE)
find_package(PkgConfig REQUIRED)
find_package(tomlplusplus QUIET)
find_package(CLI11 REQUIRED)
find_package(PNG REQUIRED)
find_package(Threads REQUIRED)

# Where tests and benchmarks find the real data sets (never copied into the project).
set(MARVEL_SHARED_DATA_DIR "${CMAKE_CURRENT_SOURCE_DIR}/../shared/data"
    CACHE PATH "Directory of the shared real data sets")

add_subdirectory(core)
add_subdirectory(hal)
add_subdirectory(drivers)
add_subdirectory(sim)
add_subdirectory(boards)
add_subdirectory(firmware)
add_subdirectory(tools)
add_subdirectory(tools/deploy)  # install rules, systemd unit, Debian packages (docs/deploy.md)

if(MARVEL_BUILD_TESTS)
  enable_testing()
  add_subdirectory(tests)
endif()
