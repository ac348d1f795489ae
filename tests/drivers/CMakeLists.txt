# Driver tests: POSIX drivers against the HAL conformance suites.
marvel_test(test_drivers
  SOURCES test_posix_drivers.cpp
  DEPS marvel_drivers marvel_hal_conformance)
# The service manager's notifications (sd_notify) against a socket the test binds.
marvel_test(test_service_notifier SOURCES test_service_notifier.cpp
  DEPS marvel_drivers marvel_run_program LABELS unit)
add_subdirectory(can)
add_subdirectory(gpio)
add_subdirectory(v4l2)
