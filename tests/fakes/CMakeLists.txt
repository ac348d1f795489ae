# Test-only fakes of the HAL devices (named Fake*).
add_library(marvel_test_fakes STATIC fake_devices.cpp)
target_include_directories(marvel_test_fakes PUBLIC "${CMAKE_CURRENT_SOURCE_DIR}")
target_link_libraries(marvel_test_fakes PUBLIC marvel_hal)
marvel_target_defaults(marvel_test_fakes)
