# HAL tests: the conformance suites (conformance/*.hpp, shared with every implementation's
# tests) run against the simulated devices and fakes.
marvel_test(test_hal
  SOURCES test_conformance_sim.cpp test_hal_types.cpp
  DEPS marvel_sim marvel_test_fakes)
target_include_directories(test_hal PRIVATE "${CMAKE_CURRENT_SOURCE_DIR}")

add_library(marvel_hal_conformance INTERFACE)
target_include_directories(marvel_hal_conformance INTERFACE "${CMAKE_CURRENT_SOURCE_DIR}")
target_link_libraries(marvel_hal_conformance INTERFACE marvel_hal Catch2::Catch2)
